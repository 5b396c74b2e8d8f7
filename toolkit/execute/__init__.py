"""The executor: ticks trees with BehaviorTree.CPP 4.10 semantics."""
