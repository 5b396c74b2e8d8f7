"""The benchmark: structural requirements of tasks, plausible wrong trees, and the kill rate."""
