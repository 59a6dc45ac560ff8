"""The SSP 1.0 schemas (shipped with fmpy, fmpy/ssp/schema/): schema_problems() lists an .ssd
or .ssv file's schema errors with line numbers. lxml is the validator; without it, a one-line
note says the file was not checked."""

from __future__ import annotations

from pathlib import Path

import fmpy

SCHEMAS = {"SystemStructureDescription": "SystemStructureDescription.xsd",
           "ParameterSet": "SystemStructureParameterValues.xsd"}


def schema_dir() -> Path:
    return Path(fmpy.__file__).parent / "ssp" / "schema"


def schema_problems(path: str | Path) -> list[str]:
    """The SSP 1.0 schema errors of an .ssd or .ssv file ('FILE:LINE: message'), [] when it
    is valid; a one-line note when lxml (the validator) is not installed."""
    try:
        from lxml import etree  # optional: lxml (the ssp extra) validates
    except ImportError:
        return [f"{Path(path).name}: not checked against the SSP 1.0 schema (install lxml)"]
    path = Path(path)
    try:
        doc = etree.parse(str(path))
    except etree.XMLSyntaxError as exc:
        return [f"{path.name}: not well-formed XML: {exc}"]
    local = etree.QName(doc.getroot()).localname
    xsd = SCHEMAS.get(local)
    if xsd is None:
        return [f"{path.name}: root element {local} is not an SSP 1.0 document"]
    schema = _schema(xsd)
    if schema.validate(doc):
        return []
    return [f"{path.name}:{e.line}: {e.message}" for e in schema.error_log]


_SCHEMA_CACHE: dict = {}


def _schema(xsd: str):
    from lxml import etree  # optional: lxml (the ssp extra) validates

    if xsd not in _SCHEMA_CACHE:
        _SCHEMA_CACHE[xsd] = etree.XMLSchema(etree.parse(str(schema_dir() / xsd)))
    return _SCHEMA_CACHE[xsd]


__all__ = ["SCHEMAS", "schema_dir", "schema_problems"]
