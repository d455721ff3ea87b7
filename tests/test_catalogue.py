"""The catalogue: rule names pinned, and messages with the arguments they were made from."""

from __future__ import annotations

import re
import string

from animsdl import read
from animsdl.sdl.catalogue import QUOTED_LIMIT, RULES

#: Every code's SARIF name. A name is published like a code: this list only ever grows; a title
#: reworded after publication keeps its name with ``name=`` in the catalogue.
NAMES = {
    "SDL001": "NotUtf8TextBinarySdl",
    "SDL002": "EmptyFile",
    "SDL003": "NotUtf8ReadAsWindows1252",
    "SDL101": "UnexpectedCharacter",
    "SDL102": "UnterminatedComment",
    "SDL103": "UnterminatedString",
    "SDL104": "InvalidNumber",
    "SDL105": "PreprocessorDirectiveIgnored",
    "SDL106": "IncludeNotResolved",
    "SDL107": "IncludeCycle",
    "SDL108": "FilePathIsAbsoluteOrLeavesTheBatch",
    "SDL201": "ExpectedTokenMissing",
    "SDL202": "UnbalancedBracesOrParentheses",
    "SDL203": "StatementOutsideAnySectionOrUnknownStatement",
    "SDL204": "UnexpectedEndOfFile",
    "SDL206": "SectionRepeatedOrOutOfOrder",
    "SDL207": "EnvironmentModelSectionSkipped",
    "SDL208": "NestingTooDeep",
    "SDL209": "DiagnosticLimitReached",
    "SDL301": "NameDeclaredTwice",
    "SDL302": "UndefinedName",
    "SDL303": "UnknownComponentSkipped",
    "SDL304": "RequiredComponentMissing",
    "SDL305": "ComponentGivenTwice",
    "SDL310": "DegreeOutOfRange",
    "SDL311": "KnotCountDoesNotMatchTheCvs",
    "SDL312": "KnotsDecrease",
    "SDL313": "TooFewCvsForTheDegree",
    "SDL314": "CvWeightNotPositive",
    "SDL315": "FullTextbookKnotVectorGiven",
    "SDL316": "KnotMultiplicityAboveDegree",
    "SDL317": "EmptyParameterDomain",
    "SDL320": "ParameterCurveWithoutVertices",
    "SDL321": "VertexTimesNotStrictlyIncreasing",
    "SDL322": "UnknownTangentType",
    "SDL323": "TangentVector00",
    "SDL324": "VerticalTangent",
    "SDL325": "TangentVectorDisagreesWithItsType",
    "SDL326": "TanStepInTangentHasNoEffect",
    "SDL330": "UnknownExtrapolationType",
    "SDL331": "PreTypeGivenToOutOrPostToIn",
    "SDL332": "IdentityOnMotionPath",
    "SDL333": "MotionCurveDoesNotNameCurve",
    "SDL340": "DeclarationNotUsedByAnimationSkipped",
    "SDL341": "ExpressionError",
    "SDL342": "NotVertexOrCvOfTheListKind",
    "SDL401": "NoHierarchySection",
    "SDL402": "HierarchyWithoutAnyBlock",
    "SDL403": "ChannelBeforeAnyTypeStatement",
    "SDL404": "SecondTypeStatementInBlock",
    "SDL405": "UnknownItemType",
    "SDL406": "WrongTypeStatementArguments",
    "SDL407": "ChannelNotValidForTheItemType",
    "SDL408": "ChannelGivenTwiceOnOneItem",
    "SDL409": "MotionPathWithoutAnAxis",
    "SDL410": "AxisOnAnActionThatIsNotMotionPath",
    "SDL411": "BadAxis",
    "SDL412": "MotionPathUsedAsTimeWarp",
    "SDL413": "TimeWarpRunsBackwards",
    "SDL414": "ScalarUsedAsTimeWarp",
    "SDL415": "UnknownIkSolverType",
    "SDL416": "IkTypeStatementNeedsHandleRootAndEndEffector",
    "SDL420": "ActionDeclaredButUsedByNoChannel",
    "SDL421": "ChannelNamesSomethingThatIsNotAnAction",
}


def test_every_rule_name_is_pinned() -> None:
    assert {code: rule.name for code, rule in RULES.items()} == NAMES


def test_rule_names_are_unique_pascal_case_identifiers() -> None:
    """The SARIF Multitool's test of a Pascal-case identifier (SARIF2012)."""
    assert len(set(NAMES.values())) == len(NAMES)
    # The Multitool's ^(\p{Lu}[\p{Ll}\p{Nd}]+)*$ over ASCII names, at least one word.
    assert [name for name in NAMES.values() if not re.fullmatch(r"([A-Z][a-z0-9]+)+", name)] == []


def test_a_megabyte_keyword_makes_a_message_of_a_line_with_the_whole_range() -> None:
    keyword = "k" * (1 << 20)
    (diagnostic,) = [d for d in read(f"DEFINITION\n{keyword} x;\n").diagnostics if d.code == "SDL340"]
    assert len(diagnostic.message) < 4 * QUOTED_LIMIT
    assert "1,048,456 more characters" in diagnostic.message
    assert diagnostic.end - diagnostic.start == len(keyword)


def test_every_template_renders_as_str_format_writes_it() -> None:
    """``render`` joins the parsed pieces with the arguments: the same text ``str.format`` makes
    of the template, for every rule and variant (numbers where a spec asks for one)."""
    for rule in RULES.values():
        for variant, template in rule.messages.items():
            names = {name: spec for _, name, spec, _ in string.Formatter().parse(template) if name}
            fields: dict[str, object] = {name: 231 if spec else f"<{name}>" for name, spec in names.items()}
            assert rule.render(variant, **fields)[0] == template.format(**fields), (rule.code, variant)


def test_every_message_holds_a_value() -> None:
    """A message says which one (SARIF2014): the file, the token, the expression, a count."""
    fixed = [
        (rule.code, variant)
        for rule in RULES.values()
        for variant in rule.messages
        if not any(isinstance(piece, int) for piece in rule.pieces(variant))
    ]
    assert fixed == []


def test_every_value_in_a_message_is_in_single_quotes() -> None:
    """The wording every output shares (docs/semantics.md): each field directly inside single
    quotes, as SARIF2015 checks, what the parser expected (SDL201, SDL204) included."""
    unquoted = {
        (rule.code, variant, name)
        for rule in RULES.values()
        for variant, template in rule.messages.items()
        for _, name, _, _ in string.Formatter().parse(template)
        if name is not None
    } - {
        (rule.code, variant, name)
        for rule in RULES.values()
        for variant, template in rule.messages.items()
        for name in re.findall(r"'\{(\w+)(?::[^}]*)?\}'", template)
    }
    assert unquoted == set()
