"""The lark grammars of the play language and of playbook files (see the package docstring).

Both are LALR(1) grammars used with lark's contextual lexer, so a word is read as a keyword only where a
keyword may stand (``none`` starts a step, but is an ordinary word elsewhere) and the text after ``PLAY`` is
read to the end of the line. Comments (``#`` to the end of the line) and blank lines are part of the newline
token; spaces and tabs are ignored everywhere else, so indentation means nothing.
"""

from __future__ import annotations

__all__ = ["PLAY_GRAMMAR", "PLAYBOOK_GRAMMAR"]

PLAY_GRAMMAR = r"""
start: _NL? file_field? play*

file_field: "FIELD" WORD _NL

play: "PLAY" PLAY_NAME _NL clause*

?clause: applicable | done | timeout | fixedroles | orole | field_decl | role

applicable: "APPLICABLE" conj _NL (conj _NL)*
done: "DONE" OUTCOME conj _NL (conj _NL)*
conj: pred+
pred: BANG? WORD                          -> pred_word
    | BANG? "{" WORD number+ "}"          -> pred_param

timeout: "TIMEOUT" number _NL
fixedroles: "FIXEDROLES" INT+ _NL
orole: "OROLE" INT WORD _NL
field_decl: "FIELD" WORD _NL

role: "ROLE" INT step? _NL (step _NL)*
?step: NONE                               -> none_step
     | WORD item*                         -> tactic_step
?item: WORD                               -> word_item
     | number                             -> number_item
     | ELLIPSIS                           -> ellipsis_item
     | coord
     | region

coord: "{" COORD_FLAGS? SIGNED_NUMBER SIGNED_NUMBER DYNAMIC? "}"
region: "{" CIRCLE coord number "}"       -> circle
      | "{" RECT coord coord number "}"   -> rect

number: SIGNED_NUMBER

NONE: "none"
OUTCOME: /(success|failure|succeeded|failed|completed|aborted)(?![A-Za-z0-9_-])/
PLAY_NAME: /[^\s#][^\n#]*/
WORD: /[A-Za-z_][A-Za-z0-9_\-]*/
INT: /[0-9]+(?![0-9.eE])/
SIGNED_NUMBER: /[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?/
ELLIPSIS: "..."
BANG: "!"
COORD_FLAGS: /[AaBbSs][Bb]?d?(?![A-Za-z0-9_])/
DYNAMIC: /d(?![A-Za-z0-9_])/
CIRCLE: /[Cc](?![A-Za-z0-9_])/
RECT: /[Rr](?![A-Za-z0-9_])/

_NL: /((#[^\n]*)?\r?\n[ \t]*)+/
%ignore /[ \t]+/
"""

PLAYBOOK_GRAMMAR = r"""
start: _NL? entry*

?entry: include | weighted

include: INCLUDE PATH _NL
weighted: WEIGHT PATH _NL

INCLUDE: /include(?=[ \t])/
WEIGHT: /[+-]?([0-9]+(\.[0-9]*)?|\.[0-9]+)([eE][+-]?[0-9]+)?(?=[ \t])/
PATH: /[^\s#][^\n#]*/

_NL: /((#[^\n]*)?\r?\n[ \t]*)+/
%ignore /[ \t]+/
"""
