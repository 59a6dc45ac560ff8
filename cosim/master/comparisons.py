"""The comparison operators of a stop condition (`output op threshold`), defined once.

OPERATORS is the table every user reads: the master's Settings.stop_when, a mapping's
stop_when, a system description's StopCondition. CODES numbers them for the compiled loop
(cosim/master/compiled_loop.c's when_op: 0 <=, 1 <, 2 >=, 3 >). FLIP is each one's mirror
(a < b is b > a), for a stop condition read through a negative gain.
"""

from __future__ import annotations

import operator

OPERATORS = {"<=": operator.le, "<": operator.lt, ">=": operator.ge, ">": operator.gt}
CODES = {op: i for i, op in enumerate(OPERATORS)}
FLIP = {"<=": ">=", "<": ">", ">=": "<=", ">": "<"}

__all__ = ["CODES", "FLIP", "OPERATORS"]
