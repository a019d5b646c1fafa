"""Built-in scaling: the similarity kind of [scaling] and its presets."""
