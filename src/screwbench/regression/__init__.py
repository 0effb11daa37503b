"""The CI regression check: a baseline of the friction ratio and the check against it
(`screwbench baseline`, `screwbench check`; docs/ci_check.md)."""
