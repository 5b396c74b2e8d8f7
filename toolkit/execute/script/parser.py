"""Precedence-climbing parser matching BT.CPP 4.10's ``ScriptParser``.

Binding powers, loosest first::

    2   := = += -= *= /=     the right side is a whole expression, so
                             ``a = b = 1`` nests to the right
    4   ? :                  the else branch may hold another ternary but
                             not an assignment
    6   ||
    8   &&
    10  == != < > <= >=      chained: ``a < b < c`` means a<b and b<c
    12  | ^
    14  &
    16  + - ..
    18  * /
    20  prefix - ~ !         bind tighter than any infix operator

Consequences worth knowing: ``a & b == c`` is ``(a & b) == c`` (unlike C),
``-x * y`` is ``(-x) * y``, and all binary operators are left-associative.

Statements are expressions separated by optional ``;`` (``a:=1 b:=2`` is two
statements). An assignment to something that is not a variable name
(``3 = 4``) parses and fails only when run, as in BT.CPP. Parse errors:
an unexpected token where an operand belongs, an invalid token, a missing
``)`` or ternary ``:``, a real literal out of double range, and an empty
script.
"""

from __future__ import annotations

from .errors import ScriptSyntaxError
from .nodes import Assignment, Binary, Comparison, Literal, Name, Ternary, Unary
from .tokens import T, Token, tokenize
from .values import parse_double_prefix, parse_int_prefix

ASSIGNMENT_BP = 2
TERNARY_BP = 4
COMPARISON_BP = 10
PREFIX_BP = 20

_LEFT_BP = {
    T.COLONEQ: ASSIGNMENT_BP, T.EQ: ASSIGNMENT_BP, T.PLUSEQ: ASSIGNMENT_BP,
    T.MINUSEQ: ASSIGNMENT_BP, T.STAREQ: ASSIGNMENT_BP, T.SLASHEQ: ASSIGNMENT_BP,
    T.QUESTION: TERNARY_BP,
    T.PIPEPIPE: 6,
    T.AMPAMP: 8,
    T.EQEQ: COMPARISON_BP, T.BANGEQ: COMPARISON_BP, T.LT: COMPARISON_BP,
    T.GT: COMPARISON_BP, T.LE: COMPARISON_BP, T.GE: COMPARISON_BP,
    T.PIPE: 12, T.CARET: 12,
    T.AMP: 14,
    T.PLUS: 16, T.MINUS: 16, T.DOTDOT: 16,
    T.STAR: 18, T.SLASH: 18,
}
_ASSIGNMENTS = {T.COLONEQ, T.EQ, T.PLUSEQ, T.MINUSEQ, T.STAREQ, T.SLASHEQ}
_COMPARISONS = {T.EQEQ, T.BANGEQ, T.LT, T.GT, T.LE, T.GE}
_PREFIX = {T.MINUS: "-", T.TILDE: "~", T.BANG: "!"}


class _Parser:
    def __init__(self, tokens: list[Token]):
        self.tokens = tokens
        self.i = 0

    # -- token access
    def peek(self) -> Token:
        return self.tokens[self.i]

    def advance(self) -> Token:
        tok = self.tokens[self.i]
        if tok.type is not T.END:
            self.i += 1
        return tok

    def expect(self, kind: T, what: str) -> Token:
        tok = self.peek()
        if tok.type is not kind:
            raise ScriptSyntaxError(
                f"syntax error at position {tok.pos}: {what}, found '{tok.text}'", tok.pos)
        return self.advance()

    # -- grammar
    def statements(self) -> list[object]:
        out = []
        while self.peek().type is not T.END:
            out.append(self.expression(0))
            while self.peek().type is T.SEMICOLON:
                self.advance()
        return out

    def prefix(self) -> object:
        tok = self.peek()
        kind = tok.type
        if kind in _PREFIX:
            self.advance()
            return Unary(_PREFIX[kind], self.expression(PREFIX_BP), tok.pos)
        if kind is T.LPAREN:
            self.advance()
            inner = self.expression(0)
            self.expect(T.RPAREN, "a closing ')' was expected")
            return inner
        if kind is T.BOOLEAN:
            self.advance()
            return Literal(1.0 if tok.text == "true" else 0.0, tok.pos)
        if kind is T.INTEGER:
            self.advance()
            return Literal(_integer_literal(tok.text), tok.pos)
        if kind is T.REAL:
            self.advance()
            value = parse_double_prefix(tok.text)
            if value is None:
                raise ScriptSyntaxError(
                    f"the number '{tok.text}' at position {tok.pos} is out of the range of a double",
                    tok.pos)
            return Literal(value, tok.pos)
        if kind is T.STRING:
            self.advance()
            return Literal(tok.text, tok.pos)
        if kind is T.IDENTIFIER:
            self.advance()
            return Name(tok.text, tok.pos)
        if kind is T.ERROR:
            raise ScriptSyntaxError(f"invalid token '{tok.text}' at position {tok.pos}", tok.pos)
        raise ScriptSyntaxError(
            f"an operand was expected at position {tok.pos}, found '{tok.text}'", tok.pos)

    def expression(self, min_bp: int) -> object:
        left = self.prefix()
        while True:
            tok = self.peek()
            lbp = _LEFT_BP.get(tok.type, -1)
            if lbp < 0 or lbp < min_bp:
                return left
            if tok.type in _ASSIGNMENTS:
                self.advance()
                return Assignment(tok.type.value, left, self.expression(0), tok.pos)
            if tok.type is T.QUESTION:
                self.advance()
                then = self.expression(0)
                self.expect(T.COLON, "the ':' of a ternary expression was expected")
                return Ternary(left, then, self.expression(TERNARY_BP), tok.pos)
            if tok.type in _COMPARISONS:
                ops: list[str] = []
                operands = [left]
                while self.peek().type in _COMPARISONS:
                    ops.append(self.advance().type.value)
                    operands.append(self.expression(COMPARISON_BP + 1))
                left = Comparison(tuple(ops), tuple(operands), tok.pos)
                continue
            self.advance()
            left = Binary(tok.type.value, left, self.expression(lbp + 1), tok.pos)


def _integer_literal(text: str) -> int:
    """Decimal or hex literal as an int64; out of range reads as 0, as in BT.CPP."""
    if len(text) > 2 and text[0] == "0" and text[1] in "xX":
        value = parse_int_prefix(text[2:], base=16)
    else:
        value = parse_int_prefix(text)
    return 0 if value is None else value


def parse_statements(code: str) -> list[object]:
    """Parse ``code`` into its statements (possibly none); raise ScriptSyntaxError."""
    try:
        return _Parser(tokenize(code)).statements()
    except RecursionError:
        raise ScriptSyntaxError("the script is nested too deeply to be parsed", 0) from None
