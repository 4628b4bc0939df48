"""The JSON Schema of the mechanism file, generated from the Pydantic models."""

from __future__ import annotations

from typing import Any

from . import __version__
from .model import Mechanism

SCHEMA_ID = "https://manipcli.invalid/schema/mechanism-1.json"


def json_schema() -> dict[str, Any]:
    """The schema of a mechanism file (JSON Schema 2020-12), every field with a description."""
    schema = Mechanism.model_json_schema(mode="validation")
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": SCHEMA_ID,
        "title": "manipcli mechanism file",
        "description": (
            f"A cooperating system or closed chain for manipcli {__version__}: limbs of "
            "Denavit-Hartenberg joints, actuated or passive, touching one object at contacts."
        ),
        **{k: v for k, v in schema.items() if k not in ("title", "description")},
    }
