"""A draft mapping for a third-party FMU: `entry-cosim check FMU --role R --suggest-mapping OUT`.

Every contract variable of the role (for a guidance: also every plant signal that could feed
one of its inputs) is matched against the FMU's variables of the right causality and type
whose declared unit has the contract's dimension, by a score from

* the name's words against the contract name and its usual short names (h, V, gamma, psi,
  sigma, k_rho, Ddot, done, ...),
* the description's words against the contract's description,
* the unit (same dimension; a variable that declares no unit is a weaker candidate for a
  contract variable with a dimension than for a dimensionless one),
* the FMU's own words: a description that names a contract variable ("longitude", "flight
  path angle", "drag acceleration") outweighs a symbol guess from the name (theta, phi:
  the paper's are latitude and longitude, another author's may be the other way round).
  Where the two disagree the draft says so on the line: `conflict: name suggests latitude,
  description says longitude`.

Types compare by kind (FMI 3.0 Float64 is the contract's Real, Int32 its Integer), and a
unit is the variable's own or its declaredType's (mapping.unit_of).

Pairs are taken best first, each side once. An exact name match is written as it is; every
other line carries a `# guess:` comment saying why, so that the user edits instead of typing.
Units are not written: a name alone converts through both sides' unit definitions (or,
where the FMU declares no unit, the line gets an explicit gain to set).
"""

from __future__ import annotations

from pathlib import Path

from ..fmu_src.contract import interface
from ..fmu_src.contract.interface import tier_of

from .contract import read_md
from ..components.component import kind
from .mapping import SYNONYMS, TABLES, contract_unit, fmu_unit, unit_of, words

_STOP = {"the", "a", "of", "and", "in", "from", "to", "at", "as", "it", "by", "is", "on", "its",
         "d", "l", "r", "v", "h", "s", "m"}


def _candidates(role: str):
    """(contract key, contract Variable, the causality it has in this FMU)."""
    out = [(v.name, v, v.causality) for v in TABLES[role]]
    if role == "controller":
        own = {v.name for v in TABLES[role]}
        out += [(v.name, v, "input") for v in interface.PLANT_VARIABLES
                if v.causality == "output" and v.name not in own]
    return out


def _dims_ok(md, var, cv) -> tuple[bool, str]:
    if cv.kind != "Real" or kind(var.type) != "Real":
        return True, ""
    unit = unit_of(var)
    if not unit:
        return True, "declares no unit"
    fu = fmu_unit(md, unit)
    if fu is None:
        return False, ""
    return fu[0] == contract_unit(cv.unit or "1"), f"unit {unit}"


_SPELLED = {"accel": "acceleration"}
DESCRIPTION_WEIGHT = 3.0  # above a name hit (2) plus a unit (0.5): the FMU's words win


def _phrase(key: str) -> str:
    return " ".join(_SPELLED.get(w, w) for w in words(key))


def described(var, keys) -> str | None:
    """The contract key among keys that the variable's description names: the description
    begins with that name spelled out ("Longitude", "Drag acceleration D as measured",
    "Flight path angle"; a leading "the" or "a" aside), the longest such name; None when it
    begins with none ("Time derivative of the drag acceleration" names no variable)."""
    text = [w for w in words(var.description or "")]
    while text and text[0] in ("the", "a", "an"):
        text = text[1:]
    found = [(len(_phrase(k).split()), k) for k in keys
             if text[:len(_phrase(k).split())] == _phrase(k).split()]
    return max(found)[1] if found else None


def _name_hits(key, var) -> list[str]:
    keys = set(words(key)) | set(SYNONYMS.get(key, []))
    return [w for w in words(var.name) if w in keys or w.rstrip("0123456789") in keys]


def _score(key, cv, var) -> tuple[float, list[str]]:
    why = []
    hits = _name_hits(key, var)
    score = 2.0 * len(hits)
    if hits:
        why.append(f"name {'/'.join(hits)}")
    dw = {w for w in words(var.description or "") if w not in _STOP}
    cw = {w for w in words(cv.description) if w not in _STOP} | set(words(key))
    common = sorted(dw & cw)
    score += 0.75 * len(common)
    if common:
        why.append("description " + "/".join(common[:3]))
    return score, why


def _conflict(var, said, keys) -> str:
    """'name suggests X, description says Y' when the variable's name points only to other
    contract keys than the one its description names (said), else ''."""
    if said is None or _name_hits(said, var):
        return ""
    by_name = sorted((-len(_name_hits(k, var)), k) for k in keys if _name_hits(k, var))
    return f"name suggests {by_name[0][1]}, description says {said}" if by_name else ""


def suggest(path: str | Path, role: str) -> tuple[list[tuple], list, object]:
    """[(key, FMU variable, score, reasons, exact)] best first, the FMU variables left, md."""
    md = read_md(path)
    variables = [v for v in md.modelVariables if v.causality in ("input", "output", "parameter")]
    candidates = _candidates(role)
    keys_of = {c: [k for k, _, cc in candidates if cc == c]
               for c in ("input", "output", "parameter")}
    said = {v.name: described(v, keys_of[v.causality]) for v in variables}
    pairs = []
    for key, cv, causality in candidates:
        for v in variables:
            if v.causality != causality:
                continue
            if key == "termination":
                if kind(v.type) not in ("Integer", "Boolean", "Real"):
                    continue
            elif kind(v.type) != cv.kind:
                continue
            ok, unit_note = _dims_ok(md, v, cv)
            if not ok:
                continue
            exact = v.name == key
            score, why = (100.0, []) if exact else _score(key, cv, v)
            if not exact and said[v.name] is not None:
                conflict = _conflict(v, said[v.name], keys_of[causality])
                if said[v.name] == key:
                    score += DESCRIPTION_WEIGHT
                    if conflict:
                        why.insert(0, "conflict: " + conflict + ", the description taken")
                elif conflict:
                    score -= DESCRIPTION_WEIGHT  # its own words name another variable
            if key == "termination" and v.type == "Boolean":
                score += 1.0
            if score < 1.5:
                continue
            if unit_note:
                why.append(unit_note)
                score += 0.5 if unit_note.startswith("unit") else 0.0
                if unit_note == "declares no unit" and (cv.unit or "1") != "1":
                    score -= 1.0  # a quantity with a dimension would declare its unit
            if tier_of(cv, role) in ("loop", "summary"):
                score += 0.25
            pairs.append((score, key, v, why, exact))
    pairs.sort(key=lambda p: -p[0])
    taken_keys, taken_vars, chosen = set(), set(), []
    for score, key, v, why, exact in pairs:
        if key in taken_keys or v.name in taken_vars:
            continue
        taken_keys.add(key)
        taken_vars.add(v.name)
        chosen.append((key, v, score, why, exact))
    left = [v for v in variables if v.name not in taken_vars]
    return chosen, left, md


def render(path: str | Path, role: str) -> tuple[str, int]:
    """The draft mapping's TOML text and the number of lines marked as guesses."""
    chosen, left, md = suggest(path, role)
    by_key = {c[0]: c for c in chosen}
    name = Path(path).name
    lines = [f"# Draft {role} mapping for {name}, written by entry-cosim check --suggest-mapping.",
             "# Keys are contract names (docs/interface.md), values this FMU's names. Lines",
             "# marked 'guess' were matched by name, description and unit: check each one.",
             "# A name alone converts through both unit definitions; add gain/offset to override.",
             f'role = "{role}"']
    guesses = 0
    if role == "plant" and "termination" not in by_key:
        rhs = "trigger_velocity" if "trigger_velocity" in by_key else "503"
        lines.append(f'# stop_when = "velocity <= {rhs}"   # guess: no stop signal found; the '
                     "master can stop on a condition")
        guesses += 1
    lines += ["", "[variables]"]
    order = [k for k, _, _ in _candidates(role)]
    for key in order:
        c = by_key.get(key)
        cv = next(v for k, v, _ in _candidates(role) if k == key)
        tier = tier_of(cv, role)
        if c is None:
            if tier == "loop" and (role == "plant" or cv.causality == "output"):
                lines.append(f'# {key} = "..."   # not found: the loop needs it')
            continue
        _, v, score, why, exact = c
        unit = unit_of(v)
        needs_gain = (cv.kind == "Real" and kind(v.type) == "Real" and not unit
                      and (cv.unit or "1") != "1")
        value = (f'{{ name = "{v.name}", gain = 1.0 }}' if needs_gain else f'"{v.name}"')
        comment = []
        if not exact:
            comment.append("guess: " + ", ".join(why))
        if needs_gain:
            comment.append(f"declares no unit: set gain (and offset) so that FMU value = gain * "
                           f"contract value [{cv.unit}] + offset")
        if unit and cv.kind == "Real" and unit != cv.unit:
            comment.append(f"{unit} <-> {cv.unit or '1'} converted from its unit definition")
        elif unit and not v.unit:
            comment.append(f"{unit} from its declared type {v.declaredType.name}")
        if comment:
            guesses += not exact or needs_gain
            lines.append(f"{key} = {value}   # " + "; ".join(comment))
        else:
            lines.append(f"{key} = {value}")
    for v in left:
        lines.append(f"# not mapped: {v.name} ({v.type} {v.causality}"
                     f"{', ' + unit_of(v) if unit_of(v) else ''}): no contract variable "
                     "matched")
    return "\n".join(lines) + "\n", guesses


def write_suggestion(path: str | Path, role: str, out: str | Path) -> tuple[Path, int]:
    text, guesses = render(path, role)
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return out, guesses


__all__ = ["render", "suggest", "write_suggestion"]
