"""Validation of any FMU of these models against the package's exact references
(`tirefriction validate`): its model description, its ModelStructure, the reference cases at
several step sizes and the bad-input cases."""
