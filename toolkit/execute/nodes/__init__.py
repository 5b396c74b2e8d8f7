"""Node implementations: BT.CPP's built-ins (controls, decorators, actions) and Nav2's control nodes."""
