"""A trajectory function for tests/data/schema/rich.toml."""


def wave(t):
    return (1.3, 0.7 - 0.01 * t, 0.0), (0.0, -0.01, 0.0), (0.0, 0.0, 0.0)
