"""The diagnostic catalogue as documents: every rule, or one by its code."""

from __future__ import annotations

from ..documents import RuleList, RuleModel, rule_list, rule_model
from ..sdl.catalogue import RULES

__all__ = ["UnknownRule", "rule", "rules"]


class UnknownRule(LookupError):
    """No rule has this code; the message says where the codes are listed."""

    def __init__(self, code: str) -> None:
        super().__init__(f"no diagnostic {code!r}: codes are SDL001 to SDL421, listed at /v1/rules")
        self.code = code


def rules() -> RuleList:
    return rule_list()


def rule(code: str) -> RuleModel:
    """The rule with ``code`` (case-insensitive); raises ``UnknownRule``."""
    found = RULES.get(code.upper())
    if found is None:
        raise UnknownRule(code)
    return rule_model(found)
