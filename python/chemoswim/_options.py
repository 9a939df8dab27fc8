"""Keyword options to the JSON object of config fields the Rust side lays over its defaults."""

import json
import operator


def options_json(**fields):
    """The given (not None) fields as a JSON object; NumPy scalars become Python numbers."""
    out = {}
    for name, value in fields.items():
        if value is None:
            continue
        if hasattr(value, "item"):
            value = value.item()
        if isinstance(value, tuple):
            value = list(value)
        out[name] = value
    return json.dumps(out)


def check_seed(seed):
    """A seed for the Rust side: an int in [0, 2**64)."""
    if isinstance(seed, bool):
        raise TypeError("seed must be an int, got bool")
    try:
        seed = operator.index(seed)
    except TypeError:
        raise TypeError(f"seed must be an int, got {type(seed).__name__}") from None
    if not 0 <= seed < 2**64:
        raise ValueError(f"seed must be in [0, 2**64), got {seed}")
    return seed
