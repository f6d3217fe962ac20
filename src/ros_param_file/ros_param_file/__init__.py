"""Reading ROS 2 parameter YAML files without ROS.

The file format is the one `--params-file` takes (rcl_yaml_param_parser)::

    /**:                      # or a node name, or /namespace/node
      ros__parameters:
        group:
          name: 1.0           # nested keys flatten to "group.name"

Pure Python and middleware-free so that algorithm packages, tests and benchmarks read
the same files the nodes get, with the same flattening.
"""
from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import yaml


class _RosYamlLoader(yaml.SafeLoader):
    """SafeLoader that also reads ``1e-3``, ``1.0e6`` and ``5E+2`` as floats, as rcl's parameter
    parser does (PyYAML's YAML 1.1 resolver needs a dot and a signed exponent)."""


_RosYamlLoader.add_implicit_resolver(
    'tag:yaml.org,2002:float',
    re.compile(r'^[-+]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)[eE][-+]?[0-9]+$'),
    list('-+0123456789.'))


def load_yaml(text: str) -> Any:
    """YAML with rcl's scalar typing (see _RosYamlLoader)."""
    return yaml.load(text, Loader=_RosYamlLoader)


class ParamFileError(ValueError):
    """A parameter file that is missing, malformed or not in ROS 2 format."""


def _flatten(prefix: str, value: Any, out: dict[str, Any], where: str) -> None:
    if isinstance(value, dict):
        for key, sub in value.items():
            if not isinstance(key, str):
                raise ParamFileError(f"{where}: parameter key {key!r} is not a string")
            _flatten(f"{prefix}.{key}" if prefix else key, sub, out, where)
    else:
        out[prefix] = value


def _node_matches(pattern: str, fully_qualified_name: str) -> bool:
    """rcl's node-name matching: '/**' matches every node, '*' one name token."""
    pattern = pattern if pattern.startswith(('/', '*')) else '/' + pattern
    regex = re.escape(pattern).replace(re.escape('**'), '.*').replace(re.escape('*'), '[^/]*')
    return re.fullmatch(regex, fully_qualified_name) is not None


def read_param_file(path: str | Path) -> dict[str, dict[str, Any]]:
    """Parse a ROS 2 parameter file into {node_pattern: {flat_name: value}}."""
    path = Path(path)
    try:
        text = path.read_text()
    except OSError as exc:
        raise ParamFileError(f"cannot read parameter file {path}: {exc.strerror}") from None
    try:
        doc = load_yaml(text)
    except yaml.YAMLError as exc:
        raise ParamFileError(f"{path}: malformed YAML: {exc}") from None
    if not isinstance(doc, dict):
        raise ParamFileError(f"{path}: expected a mapping of node names to 'ros__parameters'")
    result: dict[str, dict[str, Any]] = {}
    for node, body in doc.items():
        if not isinstance(body, dict) or 'ros__parameters' not in body:
            raise ParamFileError(f"{path}: entry {node!r} has no 'ros__parameters' mapping")
        params = body['ros__parameters']
        if not isinstance(params, dict):
            raise ParamFileError(f"{path}: {node!r}.ros__parameters is not a mapping")
        flat: dict[str, Any] = {}
        _flatten('', params, flat, f"{path}: {node}")
        result[str(node)] = flat
    return result


def params_for_node(path: str | Path, fully_qualified_name: str = '/**') -> dict[str, Any]:
    """The flat parameters of `path` that apply to a node (later entries override earlier)."""
    merged: dict[str, Any] = {}
    for pattern, flat in read_param_file(path).items():
        if fully_qualified_name == '/**' or _node_matches(pattern, fully_qualified_name):
            merged.update(flat)
    return merged


def section(params: dict[str, Any], prefix: str) -> dict[str, Any]:
    """The entries of a flat parameter dict under `prefix.`, with the prefix removed."""
    p = prefix + '.'
    return {k[len(p):]: v for k, v in params.items() if k.startswith(p)}
