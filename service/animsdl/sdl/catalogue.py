"""The diagnostic catalogue: every code the core can emit, with its wording.

This is the one place where diagnostic text lives: one table of rules (``sdl/rule.py`` says what a
rule is and how its messages are made). Codes are a public contract: a code is never renumbered
or reused; new checks get new codes.

SDL201 and SDL204 have one variant per expectation of the parser (``sdl/expectations.py``), so
that what was expected is fixed text with its names as quoted fields, never a phrase in a field.
"""

from __future__ import annotations

from collections.abc import Mapping

from .expectations import EXPECTED
from .rule import QUOTED_LIMIT, Rule, Severity
from .rule import make_rule as _rule

__all__ = ["QUOTED_LIMIT", "RULES", "Rule", "Severity"]

E, W, INFO = Severity.ERROR, Severity.WARNING, Severity.INFO


_ALL = [
    _rule(
        "SDL001",
        E,
        "not UTF-8 text / binary SDL",
        {
            "default": "the file is not UTF-8 text: byte '{byte}' at byte offset '{offset}' "
            "cannot be decoded",
            "nul": "the file contains a NUL byte at byte offset '{offset}': it looks like binary SDL, not text",
            "control": "the file contains the control byte '{byte}' at byte offset '{offset}': it looks "
            "like binary SDL, not text",
        },
        "Animation SDL is text. A file with a NUL byte or another control byte (other than tab, "
        "line breaks and form feed) is most likely binary SDL as Alias writes it.",
        "Convert binary SDL to text with Alias's `bsdl extract`.",
    ),
    _rule(
        "SDL002",
        E,
        "empty file",
        {
            "default": "the file '{path}' is empty",
            "blank": "the file '{path}' holds only white space",
            "comments": "the file '{path}' holds only comments and white space",
        },
        "A file with no statement at all has nothing to animate; it is usually a failed export "
        "or a truncated copy.",
        "Check that the file was written completely.",
    ),
    _rule(
        "SDL003",
        W,
        "not UTF-8: read as Windows-1252",
        "the file is not UTF-8: byte '{byte}' at byte offset '{offset}' is not UTF-8, so the file "
        "is read as Windows-1252 text",
        "Files written by older tools are often in an 8-bit code page (accented names in comments, "
        "curly quotes). Such a file is read as Windows-1252 (the five bytes that code page leaves "
        "undefined as Latin-1) and checked in full; positions are in characters of that text.",
        "Re-save the file as UTF-8 to be sure every character reads as intended.",
    ),
    _rule(
        "SDL101",
        E,
        "unexpected character",
        {
            "default": "unexpected character '{char}'",
            "code": "unexpected character '{char}' (code point '{codepoint}')",
            "run": "unexpected characters '{chars}'",
            "run_codes": "unexpected characters '{chars}' (code points '{codepoints}')",
        },
        "The character cannot start any token of the language. Non-ASCII look-alikes (curly "
        "quotes, no-break spaces, typographic dashes) from copied text are a common cause.",
        "Remove the character, or replace a look-alike by the ASCII character it imitates.",
    ),
    _rule(
        "SDL102",
        E,
        "unterminated comment",
        "unterminated comment: '{text}' is never closed",
        "A block comment runs to the end of the file, so everything after it is ignored.",
        "Close the comment with '*/'. Block comments do not nest.",
    ),
    _rule(
        "SDL103",
        E,
        "unterminated string",
        "unterminated string '{text}': the closing '\"' is missing before the end of the line",
        "Strings (channel names, item types) must end on the line where they start.",
        'Add the closing double quote; write \\" for a quote inside the string.',
    ),
    _rule(
        "SDL104",
        E,
        "invalid number",
        {
            "default": "invalid number '{text}'",
            "overflow": "number '{text}' is out of range: it overflows to infinity",
        },
        "Numbers are decimal integers or floats with an optional fraction and exponent, such as "
        "1, 1., .5, 2.5e-3; the sign is a separate operator. The value must be finite.",
        "Write the number in decimal notation, with at most one '.' and a complete exponent.",
    ),
    _rule(
        "SDL105",
        W,
        "preprocessor directive ignored",
        "preprocessor directive '{directive}' is ignored",
        "Alias's renderer passes SDL through the C preprocessor, but animation import does not: "
        "conditional sections and macros are not applied, so both branches are read as written.",
        "Expand macros and conditionals before importing the file into Alias.",
    ),
    _rule(
        "SDL106",
        E,
        "#include not resolved",
        {
            "default": "#include '{target}' is not resolved: no file of that name was submitted "
            "with this one",
            "syntax": "'{directive}' needs a file name in double quotes",
            "absolute": "#include '{target}' is not followed: an absolute path is never opened",
            "climbs": "#include '{target}' is not followed: it climbs out of the batch with '..'",
        },
        "An #include is resolved only against the other files of the same request or batch "
        "(or, on the command line, the file beside the including one), never against a server's "
        "file system. Declarations it would bring in are missing, so names may be undefined.",
        "Submit the included file together with this one, under the path the #include names.",
    ),
    _rule(
        "SDL107",
        E,
        "#include cycle",
        "#include '{target}' closes a cycle: '{chain}'",
        "Files that include each other, directly or through others, have no order in which their "
        "declarations can be read; the #include that closes the cycle is not followed.",
        "Move the shared declarations into a file that includes none of the others.",
    ),
    _rule(
        "SDL108",
        W,
        "file path is absolute or leaves the batch",
        {
            "default": "the path '{path}' is absolute; it is only a label here",
            "climbs": "the path '{path}' climbs out with '..'; it is only a label here",
        },
        "In a batch (a request with several files, the CI webhook) a file's path names it in reports "
        "and lets #include lines find it; it is never opened on any file system, so an absolute "
        "path or one climbing out with '..' cannot mean what it says.",
        "Send paths relative to the repository root.",
    ),
    _rule(
        "SDL201",
        E,
        "expected token missing",
        {variant: f"expected {phrase}, found '{{found}}'" for variant, phrase in EXPECTED.items()},
        "The parser expected a particular token here. It skips to the next ';' or brace and goes "
        "on, so each independent mistake is reported once.",
        "Insert or correct the token the message names.",
    ),
    _rule(
        "SDL202",
        E,
        "unbalanced braces or parentheses",
        {
            "default": "'{open}' is never closed",
            "close": "'{close}' has no matching '{open}'",
        },
        "Braces give the object hierarchy its shape: a missing or extra brace moves animation to "
        "another object, which Alias matches by position.",
        "Add the missing brace or parenthesis, or remove the extra one.",
    ),
    _rule(
        "SDL203",
        E,
        "statement outside any section, or unknown statement",
        {
            "default": "'{found}' is outside any section; '{section}' is assumed",
            "unknown": "unknown statement '{found}' in the '{section}' section",
            "block": "a block is not allowed in the '{section}' section",
        },
        "Every statement belongs to a section introduced by its title (DEFINITION, IK, "
        "HIERARCHY). Blocks hold only type and channel statements and child blocks.",
        "Add the section title, or move the statement into the section it belongs to.",
    ),
    _rule(
        "SDL204",
        E,
        "unexpected end of file",
        {
            variant: f"unexpected end of file at line '{{line}}': expected {phrase}"
            for variant, phrase in EXPECTED.items()
        },
        "The file ends in the middle of a statement; it may have been truncated.",
        "Complete the statement, or check that the file was copied completely.",
    ),
    _rule(
        "SDL206",
        E,
        "section repeated or out of order",
        {
            "default": "section '{section}' appears again (first at line '{line}')",
            "order": "section '{section}' comes after '{later}'; the order is DEFINITION, IK, HIERARCHY",
        },
        "An Animation SDL file has its sections once each, in the order DEFINITION, IK, "
        "HIERARCHY. The statements of a misplaced section are still read.",
        "Merge the repeated section into the first one, or move it into place.",
    ),
    _rule(
        "SDL207",
        INFO,
        "ENVIRONMENT/MODEL section skipped",
        "section '{section}' is skipped: it belongs to rendering SDL and is not checked",
        "Rendering SDL files have ENVIRONMENT and MODEL sections. Their DEFINITION actions can "
        "still be checked and evaluated; the other sections are skipped as balanced text.",
        "Nothing to do, unless the file was meant to be Animation SDL.",
    ),
    _rule(
        "SDL208",
        E,
        "nesting too deep",
        "nesting deeper than '{limit}' levels",
        "Braces, parentheses and expressions may nest up to a configured limit (1,000 by "
        "default); deeper nesting is skipped as a whole so that no input can exhaust the checker.",
        "Flatten the structure; real hierarchies and expressions are far shallower.",
    ),
    _rule(
        "SDL209",
        INFO,
        "diagnostic limit reached",
        {
            "default": "'{count}' further diagnostics are not listed (the limit is '{limit}' per file)",
            "report": "'{count}' further diagnostics are not listed (the limit is '{limit}' per report, "
            "over all its files)",
        },
        "A file with very many problems is reported up to a limit so reports stay usable.",
        "Fix the problems listed and check again.",
    ),
    _rule(
        "SDL301",
        E,
        "name declared twice",
        "'{name}' is declared twice; the first declaration stands",
        "Curves, actions and variables share one namespace; a second declaration of a name is "
        "ignored, so channels keep using the first.",
        "Rename one of the declarations, or delete the stale one.",
    ),
    _rule(
        "SDL302",
        E,
        "undefined name",
        {
            "default": "undefined name '{name}'",
            "later": "'{name}' is used before its declaration at line '{line}'",
        },
        "A name must be declared before it is used. A channel that names something undefined "
        "cannot be evaluated.",
        "Declare the name, or correct its spelling.",
    ),
    _rule(
        "SDL303",
        W,
        "unknown component, skipped",
        "unknown component '{component}' in '{name}' (kind '{kind}') is skipped",
        "Only the documented components of a declaration are read; anything else is ignored.",
        "Remove the component or correct its spelling.",
    ),
    _rule(
        "SDL304",
        E,
        "required component missing",
        {
            "default": "'{name}' (kind '{kind}') has no '{component}' component",
            "defaulted": "'{name}' (kind '{kind}') has no '{component}' component; '{value}' is assumed",
        },
        "A curve needs degree, knots and cvs; a parameter curve needs cvs; a motion curve names "
        "its curve. A missing in or out extrapolation is only a warning: CONSTANT is assumed.",
        "Add the component.",
        (E, W),
    ),
    _rule(
        "SDL305",
        E,
        "component given twice",
        "component '{component}' is given twice in '{name}' (kind '{kind}')",
        "A component may appear once; which value Alias would keep is not defined.",
        "Remove one of the two.",
    ),
    _rule(
        "SDL310",
        E,
        "degree out of range",
        {
            "default": "degree '{degree}' is out of range: the degree is an integer from 1 to 33",
            "integer": "degree '{degree}' is not an integer",
        },
        "Alias NURBS curves have degrees 1 to 33.",
        "Use an integer degree from 1 to 33 (3 for the usual cubic curve).",
    ),
    _rule(
        "SDL311",
        E,
        "knot count does not match the CVs",
        "curve '{name}' has '{count}' knots; '{cvs}' CVs of degree '{degree}' need '{expected}'",
        "Alias writes n + degree - 1 knots for n CVs (a textbook vector has two more). Any other "
        "count leaves the curve undefined.",
        "Correct the knot list or the CV list so that their lengths agree.",
    ),
    _rule(
        "SDL312",
        E,
        "knots decrease",
        "knot '{index}' ('{value}') is less than the knot before it ('{previous}')",
        "A knot vector must not decrease.",
        "Sort the knots, or correct the mistyped one.",
    ),
    _rule(
        "SDL313",
        E,
        "too few CVs for the degree",
        "curve '{name}' has '{count}' CVs; degree '{degree}' needs at least '{needed}'",
        "A NURBS curve of degree d needs at least d + 1 CVs.",
        "Add CVs or lower the degree.",
    ),
    _rule(
        "SDL314",
        E,
        "CV weight not positive",
        "CV '{index}' of curve '{name}' has weight '{weight}'; weights must be positive",
        "Rational weights must be positive for the curve to stay inside its CVs' hull and "
        "to be defined everywhere.",
        "Use a positive weight (1.0 for a non-rational curve).",
    ),
    _rule(
        "SDL315",
        W,
        "full (textbook) knot vector given",
        "curve '{name}' gives the full textbook knot vector ('{count}' knots); its first and last "
        "knots are dropped",
        "Alias writes n + degree - 1 knots; a list with two more is the textbook form, whose "
        "first and last knots have no effect.",
        "Drop the first and last knot to write the curve as Alias does.",
    ),
    _rule(
        "SDL316",
        W,
        "knot multiplicity above degree",
        "knot '{value}' is repeated '{multiplicity}' times, more than the degree '{degree}': the curve "
        "is discontinuous there",
        "An interior knot repeated more than the degree splits the curve into separate pieces.",
        "Remove the extra repetitions unless the break is intended.",
    ),
    _rule(
        "SDL317",
        E,
        "empty parameter domain",
        "curve '{name}' has an empty parameter domain, from '{low}' to '{high}'",
        "The domain of an Alias curve is [k[degree-1], k[n-1]] in its knot list; when those "
        "knots are equal the curve has no extent.",
        "Correct the knot values.",
    ),
    _rule(
        "SDL320",
        E,
        "parameter curve without vertices",
        "parameter curve '{name}' has no vertices",
        "An animation curve needs at least one vertex to have a value.",
        "Add a parameter_vertex, or delete the curve and the channels using it.",
    ),
    _rule(
        "SDL321",
        E,
        "vertex times not strictly increasing",
        {
            "default": "vertex '{index}' of '{name}' is at time '{time}', before the previous "
            "vertex's time '{previous}': times must strictly increase",
            "equal": "vertex '{index}' of '{name}' has the same time '{time}' as the vertex before "
            "it; the later one stands (the earlier is dropped for evaluation)",
        },
        "Vertices are keyframes in time order. Two at the same time are ambiguous (the later "
        "stands, as in Alias, where a key set at a time that has one replaces it); a vertex earlier than its predecessor makes the curve undefined.",
        "Sort the vertices by time and remove duplicates.",
    ),
    _rule(
        "SDL322",
        E,
        "unknown tangent type",
        "unknown tangent type '{word}'",
        "Tangent types are TAN_SMOOTH, TAN_LINEAR, TAN_FLAT, TAN_STEP, TAN_SLOW, TAN_INOUT "
        "(or TAN_IN_OUT), TAN_FAST and TAN_FIXED.",
        "Use one of the documented tangent types.",
    ),
    _rule(
        "SDL323",
        E,
        "tangent vector (0, 0)",
        "the '{side}' tangent of vertex '{index}' is (0, 0), which has no direction",
        "The tangent pair gives a direction in the (time, value) plane; (0, 0) gives none, so "
        "the curve's shape is undefined.",
        "Give the tangent a direction, e.g. (1, 0) for flat.",
    ),
    _rule(
        "SDL324",
        W,
        "vertical tangent",
        {
            "default": "the '{side}' tangent of vertex '{index}' is vertical; its slope is taken as '{slope}'",
            "steep": "the '{side}' tangent of vertex '{index}' is steeper than Alias allows; its slope is "
            "taken as '{slope}'",
        },
        "A tangent with x = 0 has infinite slope. Alias clamps tangent angles at 89.99999 "
        "degrees, so the slope is taken as ±5729577.95.",
        "Tilt the tangent if the jump was not intended.",
    ),
    _rule(
        "SDL325",
        W,
        "tangent vector disagrees with its type",
        {
            "flat": "the '{side}' tangent of vertex '{index}' is TAN_FLAT but its slope is '{slope}'",
            "linear": "the '{side}' tangent of vertex '{index}' is TAN_LINEAR but its slope '{slope}' "
            "differs from the chord slope '{chord}'",
            "smooth": "vertex '{index}' is TAN_SMOOTH but its in-slope '{in_slope}' and out-slope "
            "'{out_slope}' differ: the smooth tangent is broken",
        },
        "The stored tangent is what is evaluated. When it contradicts its type, the curve does "
        "not move as the type promises: typically a file edited by hand or by another program.",
        "Recompute the tangent in Alias, or change the tangent type to TAN_FIXED.",
    ),
    _rule(
        "SDL326",
        INFO,
        "TAN_STEP in-tangent has no effect",
        "the TAN_STEP in-tangent of vertex '{index}' has no effect: the previous vertex's "
        "out-tangent decides the segment's shape",
        "A segment is stepped when its left vertex's out-tangent is TAN_STEP, as in Maya; a "
        "TAN_STEP in-tangent alone changes nothing.",
        "Set TAN_STEP on the previous vertex's out-tangent to hold its value.",
    ),
    _rule(
        "SDL330",
        E,
        "unknown extrapolation type",
        "unknown extrapolation type '{word}'",
        "Extrapolation types are CONSTANT, LINEAR, CYCLE, OSCILLATE and IDENTITY with a PRE_ "
        "prefix for 'in' and POST_ for 'out'. Alias has no cycle-with-offset type.",
        "Use one of the documented extrapolation types.",
    ),
    _rule(
        "SDL331",
        E,
        "PRE_ type given to out or POST_ to in",
        "'{word}' is a '{prefix}' type and cannot be given to '{component}'",
        "'in' (before the first vertex) takes PRE_ types, 'out' (after the last) POST_ types.",
        "Swap the prefix.",
    ),
    _rule(
        "SDL332",
        W,
        "IDENTITY on a motion path",
        "'{word}' has no meaning on a motion path; it behaves as CONSTANT",
        "A motion path maps a percentage of arc length to a point; there is no identity mapping for it.",
        "Use CONSTANT, LINEAR, CYCLE or OSCILLATE.",
    ),
    _rule(
        "SDL333",
        E,
        "motion_curve does not name a curve",
        "motion_curve '{name}' names '{target}', which is a '{kind}', not a curve",
        "The first argument of a motion_curve must be a declared NURBS curve.",
        "Name the curve the path follows.",
    ),
    _rule(
        "SDL340",
        INFO,
        "declaration not used by animation, skipped",
        {
            "default": "the '{keyword}' declaration is not used by animation and is skipped",
            "literal": "a '{keyword}' literal standing alone declares nothing: name it "
            "('{keyword}' NAME (...);) to use it in cvs lists",
        },
        "Regular SDL declarations (lights, shaders, system variables ...) may appear in the "
        "DEFINITION section; they are kept as text and not checked.",
        "Nothing to do.",
    ),
    _rule(
        "SDL341",
        E,
        "expression error",
        {
            "default": "division by zero in '{expression}'",
            "finite": "the value of '{expression}' is not finite",
            "kind": "'{name}' is a '{kind}', not a scalar, and cannot be used in an expression",
        },
        "Numbers may be written as arithmetic expressions over numbers and scalars; the value "
        "must be a finite number.",
        "Correct the expression.",
    ),
    _rule(
        "SDL342",
        E,
        "not a vertex or CV of the list's kind",
        "'{name}' is a '{kind}', not a '{expected}': the cvs list of a '{owner}' takes '{expected}' items",
        "A cvs list may name vertices or CVs declared on their own (parameter_vertex k1 (...); "
        "cv u0 (...);); a parameter curve's list takes parameter vertices and a curve's list "
        "takes CVs. Anything else leaves the item, and the curve, undefined.",
        "Name a declaration of the right kind, or write the item in place.",
    ),
    _rule(
        "SDL401",
        W,
        "no HIERARCHY section",
        "the file has no HIERARCHY section: its '{count}' declarations animate nothing, and it cannot be "
        "imported into Alias",
        "Without HIERARCHY the actions apply to nothing. The actions are still checked and evaluable.",
        "Add a HIERARCHY section if the file is meant to animate objects.",
    ),
    _rule(
        "SDL402",
        E,
        "HIERARCHY without any block",
        "the HIERARCHY section at line '{line}' holds no block",
        "HIERARCHY must hold at least one brace block, for the picked object.",
        "Add a block, or remove the HIERARCHY title to make a library of actions.",
    ),
    _rule(
        "SDL403",
        E,
        "channel before any type statement",
        "channel '{channel}' comes before any type statement in this block",
        "A channel applies to the item named by its block's type statement; without one, the "
        "item type is unknown.",
        "Add a type statement at the start of the block.",
    ),
    _rule(
        "SDL404",
        E,
        "second type statement in a block",
        "second type statement in this block (the first is at line '{line}')",
        "A block describes one object and holds one type statement.",
        "Move the second item into a block of its own.",
    ),
    _rule(
        "SDL405",
        W,
        "unknown item type",
        "unknown item type '{type}'; its channels are not checked",
        "Known item types are Dag Node, Surface CV, Curve CV, Polyset Vertex, Camera, Light, "
        "Shader, Texture and Environment.",
        "Correct the item type's spelling.",
    ),
    _rule(
        "SDL406",
        E,
        "wrong type-statement arguments",
        {
            "default": "'{type}' takes '{expected}'; found '{found}'",
            "none": "'{type}' takes '{expected}'; found none",
        },
        "Each item type takes particular arguments: a Dag Node an optional name, a Surface CV "
        "its u and v indices, a Curve CV its CV index (or curve and CV), a Polyset Vertex its "
        "vertex index.",
        "Give the arguments the item type takes.",
    ),
    _rule(
        "SDL407",
        E,
        "channel not valid for the item type",
        "'{channel}' is not a channel of '{type}'",
        "Each item type has a fixed set of animatable channels. For cameras, lights, shaders, "
        "textures and environments only part of the set is documented, so an unknown name is "
        "a warning there.",
        "Use one of the item type's channel names.",
        (E, W),
    ),
    _rule(
        "SDL408",
        W,
        "channel given twice on one item",
        "channel '{channel}' is given twice on this item; the later one is used",
        "A channel can be driven by one action; the earlier statement is overridden.",
        "Remove one of the two statements.",
    ),
    _rule(
        "SDL409",
        E,
        "motion path without an axis",
        "motion path '{name}' needs an axis: [X], [Y] or [Z]",
        "A motion path yields a 3-D point; a channel takes one of its components.",
        "Add [X], [Y] or [Z] after the motion path's name.",
    ),
    _rule(
        "SDL410",
        E,
        "axis on an action that is not a motion path",
        "'{name}' is a '{kind}'; only a motion path takes an axis",
        "Parameter curves and scalars yield one number; an axis has nothing to select.",
        "Remove the axis.",
    ),
    _rule(
        "SDL411",
        E,
        "bad axis",
        {
            "default": "'{axis}' is not an axis: use [X], [Y] or [Z]",
            "lower": "axis '{axis}' should be upper case: '{upper}'",
        },
        "A motion path's component is selected with [X], [Y] or [Z].",
        "Use an upper-case X, Y or Z.",
        (E, W),
    ),
    _rule(
        "SDL412",
        E,
        "motion path used as a time warp",
        "motion path '{name}' cannot be a time warp: a time warp must be a parameter curve",
        "A time warp maps time to time; a motion path yields a point.",
        "Use a parameter curve as the warp.",
    ),
    _rule(
        "SDL413",
        W,
        "time warp runs backwards",
        "time warp '{name}' runs backwards between frames '{first}' and '{last}'",
        "A warp that decreases makes the animation play in reverse over that range, which is "
        "rarely intended.",
        "Make the warp's values increase with time.",
    ),
    _rule(
        "SDL414",
        W,
        "scalar used as a time warp",
        "scalar '{name}' used as a time warp freezes time at '{value}'",
        "A constant warp reads the action below it at one time only.",
        "Use a parameter curve if the animation should move.",
    ),
    _rule(
        "SDL415",
        W,
        "unknown IK solver type",
        "unknown IK solver '{solver}'; expected single chain, multi chain or spline",
        "IK handles use the single chain, multi chain or spline solver.",
        "Correct the solver name.",
    ),
    _rule(
        "SDL416",
        E,
        "IK type statement needs handle, root and end effector",
        {
            "default": "the IK type statement gives '{count}' arguments, not the three names (handle, "
            "root joint, end effector): '{found}'",
            "none": "the IK type statement gives '{count}' arguments, not the three names (handle, "
            "root joint, end effector)",
        },
        "An IK block names its handle, the root joint and the end effector, in that order.",
        "Give the three names.",
    ),
    _rule(
        "SDL420",
        INFO,
        "action declared but used by no channel",
        {
            "default": "'{name}' (kind '{kind}') is declared but used by no channel",
            "item": "'{name}' (kind '{kind}') is declared but used by no cvs list",
        },
        "An action no channel uses, or a named vertex or CV no cvs list uses, has no effect on "
        "the animation; it may be a leftover or a channel or list may name the wrong one.",
        "Use it, or delete it.",
    ),
    _rule(
        "SDL421",
        E,
        "channel names something that is not an action",
        "'{name}' is a '{kind}', not an action: a channel takes a parameter curve, a motion path or a scalar",
        "Only actions can drive a channel; curves, triples and skipped declarations cannot.",
        "Name an action; for a curve, declare a motion_curve on it.",
    ),
]

#: Every rule by code, in code order.
RULES: Mapping[str, Rule] = {rule.code: rule for rule in _ALL}
