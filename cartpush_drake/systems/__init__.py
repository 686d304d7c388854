"""The project's Drake LeafSystems, one per module."""
