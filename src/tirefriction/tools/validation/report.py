"""The reports of `tirefriction validate`: lines for a terminal, JUnit XML for CI systems (one
testsuite per FMU, one testcase per check, a failure element with every problem)."""

from pathlib import Path
from xml.etree.ElementTree import Element, ElementTree, SubElement, indent

from .validate import FMUReport


def text_report(report: FMUReport, verbose: bool = False) -> str:
    """A header line per FMU, then a line per failed check (every check when verbose)."""
    failed = [check for check in report.checks if not check.passed]
    verdict = "PASS" if not failed else f"FAIL ({len(failed)} of {len(report.checks)} checks)"
    lines = [f"{report.path}: {report.model}: {verdict}"]
    for check in report.checks:
        if check.passed and not verbose:
            continue
        lines.append(f"  {'ok  ' if check.passed else 'FAIL'} {check.name}")
        lines += [f"       {problem}" for problem in check.problems]
        lines += [f"       {note}" for note in check.notes] if verbose or not check.passed else []
    if not failed:
        worst = [note for check in report.checks for note in check.notes if " rtol " in note]
        lines.append(
            f"  {len(report.checks)} checks passed" + (f"; worst of the cases: {_worst(worst)}" if worst else "")
        )
    return "\n".join(lines)


def _worst(notes: list) -> str:
    def error(note):
        return float(note.split("error ")[1].split()[0]) if "error " in note else 0.0

    return max(notes, key=error)


def write_junit(reports: list, path: Path) -> Path:
    """The reports as JUnit XML in path."""
    suites = Element(
        "testsuites",
        name="tirefriction validate",
        tests=str(sum(len(r.checks) for r in reports)),
        failures=str(sum(not c.passed for r in reports for c in r.checks)),
    )
    for report in reports:
        suite = SubElement(
            suites,
            "testsuite",
            name=str(report.path),
            tests=str(len(report.checks)),
            failures=str(sum(not c.passed for c in report.checks)),
            errors="0",
            time=f"{sum(c.seconds for c in report.checks):.3f}",
        )
        for check in report.checks:
            case = SubElement(
                suite,
                "testcase",
                classname=f"{Path(report.path).stem}.{report.model}",
                name=check.name,
                time=f"{check.seconds:.3f}",
            )
            if not check.passed:
                failure = SubElement(case, "failure", message=check.problems[0])
                failure.text = "\n".join(check.problems)
            if check.notes:
                SubElement(case, "system-out").text = "\n".join(check.notes)
    tree = ElementTree(suites)
    indent(tree)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tree.write(path, encoding="utf-8", xml_declaration=True)
    return path
