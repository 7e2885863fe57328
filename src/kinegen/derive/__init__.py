"""SymPy derivations; each quantity is a function ``(robot, numeric) -> Kernel``."""
