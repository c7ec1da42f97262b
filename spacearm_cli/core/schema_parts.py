"""Builders of JSON Schema fragments (draft 2020-12) for the schemas of spacearm's files: closed objects,
numbers with bounds, counts, nullable values, references and arrays."""

from __future__ import annotations

from typing import Any

JSON = dict[str, Any]


def closed(properties: dict[str, JSON], description: str = "", optional: tuple[str, ...] = ()) -> JSON:
    """An object with exactly `properties` (all required but `optional`), nothing else."""
    out: JSON = {"type": "object"}
    if description:
        out["description"] = description
    out["properties"] = properties
    out["required"] = [k for k in properties if k not in optional]
    out["additionalProperties"] = False
    return out


def num(description: str, *, minimum: float | None = None, exclusive: float | None = None) -> JSON:
    """A number (bounded below by `minimum`, or strictly by `exclusive`)."""
    out: JSON = {"type": "number", "description": description}
    if minimum is not None:
        out["minimum"] = minimum
    if exclusive is not None:
        out["exclusiveMinimum"] = exclusive
    return out


def count(description: str, minimum: int = 0) -> JSON:
    """An integer of at least `minimum`."""
    return {"type": "integer", "minimum": minimum, "description": description}


def or_null(schema: JSON) -> JSON:
    """`schema`, or null."""
    if "$ref" in schema:
        return {"anyOf": [schema, {"type": "null"}]}
    kind = schema["type"]
    return {**schema, "type": [*(kind if isinstance(kind, list) else [kind]), "null"]}


def ref(name: str) -> JSON:
    return {"$ref": f"#/$defs/{name}"}


def array(items: JSON, description: str = "", size: int | None = None, min_items: int = 0) -> JSON:
    """An array of `items`: exactly `size` of them, else at least `min_items`."""
    out: JSON = {"type": "array"}
    if description:
        out["description"] = description
    out["items"] = items
    if size is not None:
        out["minItems"] = out["maxItems"] = size
    elif min_items:
        out["minItems"] = min_items
    return out


NULL: JSON = {"type": "null"}


NUMBER: JSON = {"type": "number"}
STRING: JSON = {"type": "string"}
