"""YAML as the file formats read it: safe, and a mapping that names a key
twice is an error (YAML itself lets the last one silently win, so a second
``obj1:`` or shape entry would replace the first)."""

from __future__ import annotations

from typing import Any

import yaml


class DuplicateKey(yaml.YAMLError):
    """A mapping names a key twice; ``str()`` says which, and where."""


class _StrictLoader(yaml.SafeLoader):
    pass


def _mapping(loader: _StrictLoader, node: yaml.MappingNode, deep: bool = False) -> dict[Any, Any]:
    seen: set[Any] = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise DuplicateKey(f"{key!r} is given twice (line {key_node.start_mark.line + 1})")
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _mapping)


class TooDeep(yaml.YAMLError):
    """A document nested deeper than the parser can follow (``[[[…]]]``)."""


def load_yaml(text: str) -> Any:
    """``yaml.safe_load``, refusing duplicate keys (DuplicateKey) and documents nested too deeply
    for the parser (TooDeep), both YAMLErrors."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506  (a SafeLoader subclass)
    except RecursionError:
        raise TooDeep("nested too deeply: not a file this tool reads") from None
