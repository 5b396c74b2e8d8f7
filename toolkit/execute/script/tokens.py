"""Tokenizer for the BT.CPP 4.10 script language.

It never raises: text that is not a valid token becomes an ``ERROR`` token and
the parser reports it only if it reaches it, which is exactly when BT.CPP
reports it. The lexical rules that matter for agreement:

* whitespace is only space, tab, CR and LF (a form feed is an invalid token);
* strings are single-quoted, have no escapes and keep their spaces;
  double quotes are not string delimiters;
* identifiers are ASCII letters, digits and ``_``; ``@`` may only start one;
  ``true`` and ``false`` are keywords, ``True`` is an identifier;
* numbers: decimal integers, ``0x``/``0X`` hex integers, reals with a
  fraction and/or exponent. ``65..`` is the integer 65 followed by ``..``;
  ``65.``, ``3foo``, ``3e``, ``0x``, ``0x1.5`` are invalid tokens;
* two-character operators win over one-character ones.

Positions are offsets in the Python string (BT.CPP counts bytes; the two agree
for ASCII code).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum


class T(Enum):
    INTEGER = "integer"
    REAL = "real"
    STRING = "string"
    BOOLEAN = "boolean"
    IDENTIFIER = "identifier"
    PLUS = "+"
    MINUS = "-"
    STAR = "*"
    SLASH = "/"
    DOTDOT = ".."
    AMP = "&"
    PIPE = "|"
    CARET = "^"
    TILDE = "~"
    AMPAMP = "&&"
    PIPEPIPE = "||"
    BANG = "!"
    EQEQ = "=="
    BANGEQ = "!="
    LT = "<"
    GT = ">"
    LE = "<="
    GE = ">="
    COLONEQ = ":="
    EQ = "="
    PLUSEQ = "+="
    MINUSEQ = "-="
    STAREQ = "*="
    SLASHEQ = "/="
    QUESTION = "?"
    COLON = ":"
    LPAREN = "("
    RPAREN = ")"
    SEMICOLON = ";"
    END = "end of input"
    ERROR = "error"


@dataclass(frozen=True)
class Token:
    type: T
    text: str
    pos: int


_TWO = {
    "..": T.DOTDOT, "&&": T.AMPAMP, "||": T.PIPEPIPE, "==": T.EQEQ, "!=": T.BANGEQ,
    "<=": T.LE, ">=": T.GE, ":=": T.COLONEQ, "+=": T.PLUSEQ, "-=": T.MINUSEQ,
    "*=": T.STAREQ, "/=": T.SLASHEQ,
}
_ONE = {
    "+": T.PLUS, "-": T.MINUS, "*": T.STAR, "/": T.SLASH, "&": T.AMP, "|": T.PIPE,
    "^": T.CARET, "~": T.TILDE, "!": T.BANG, "<": T.LT, ">": T.GT, "=": T.EQ,
    "?": T.QUESTION, ":": T.COLON, "(": T.LPAREN, ")": T.RPAREN, ";": T.SEMICOLON,
}
_WHITESPACE = " \t\n\r"
_LETTERS = frozenset("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ")
_DIGITS = frozenset("0123456789")
_HEX = frozenset("0123456789abcdefABCDEF")
_IDENT_CHARS = _LETTERS | _DIGITS | {"_"}
_IDENT_START = _LETTERS | {"_", "@"}


def _skip_garbage(src: str, i: int) -> int:
    """Swallow the rest of a malformed number so it becomes one invalid token."""
    while i < len(src) and (src[i] in _IDENT_CHARS or src[i] == "."):
        i += 1
    return i


def _scan_hex(src: str, i: int) -> tuple[int, bool]:
    """Scan ``0x...`` starting at the ``0``; returns (end, is_error)."""
    n = len(src)
    i += 2
    bad = False
    if i >= n or src[i] not in _HEX:
        bad = True
    else:
        while i < n and src[i] in _HEX:
            i += 1
    if i < n and (src[i] == "." or src[i] in _IDENT_CHARS):
        bad = True
        i = _skip_garbage(src, i)
    return i, bad


def _scan_decimal(src: str, i: int) -> tuple[int, bool, bool]:
    """Scan a decimal number; returns (end, is_real, is_error)."""
    n = len(src)
    real = bad = False
    while i < n and src[i] in _DIGITS:
        i += 1
    if i < n and src[i] == ".":
        if i + 1 < n and src[i + 1] == ".":
            pass  # an integer followed by the concatenation operator
        elif i + 1 < n and src[i + 1] in _DIGITS:
            real = True
            i += 1
            while i < n and src[i] in _DIGITS:
                i += 1
        else:
            bad = True
            i = _skip_garbage(src, i + 1)
    if not bad and i < n and src[i] in "eE":
        real = True
        i += 1
        if i < n and src[i] in "+-":
            i += 1
        if i >= n or src[i] not in _DIGITS:
            bad = True
        else:
            while i < n and src[i] in _DIGITS:
                i += 1
    if not bad and i < n and src[i] in _IDENT_START:
        # a letter glued to a number ("3foo"); '@' is a start char but not an
        # identifier char, so "3@" ends the bad token right after the digits
        bad = True
        while i < n and src[i] in _IDENT_CHARS:
            i += 1
    return i, real, bad


def tokenize(src: str) -> list[Token]:
    """Split ``src`` into tokens, always ending with one ``END`` token."""
    out: list[Token] = []
    n = len(src)
    i = 0
    while i < n:
        c = src[i]
        if c in _WHITESPACE:
            i += 1
            continue
        start = i
        if c == "'":
            close = src.find("'", i + 1)
            if close < 0:
                out.append(Token(T.ERROR, src[start:], start))
                i = n
            else:
                out.append(Token(T.STRING, src[start + 1:close], start))
                i = close + 1
            continue
        if c in _DIGITS:
            if c == "0" and i + 1 < n and src[i + 1] in "xX":
                i, bad = _scan_hex(src, i)
                real = False
            else:
                i, real, bad = _scan_decimal(src, i)
            kind = T.ERROR if bad else (T.REAL if real else T.INTEGER)
            out.append(Token(kind, src[start:i], start))
            continue
        if c in _IDENT_START:
            i += 1
            while i < n and src[i] in _IDENT_CHARS:
                i += 1
            text = src[start:i]
            out.append(Token(T.BOOLEAN if text in ("true", "false") else T.IDENTIFIER, text, start))
            continue
        two = _TWO.get(src[i:i + 2]) if i + 1 < n else None
        if two is not None:
            out.append(Token(two, src[i:i + 2], start))
            i += 2
            continue
        out.append(Token(_ONE.get(c, T.ERROR), c, start))
        i += 1
    out.append(Token(T.END, "", n))
    return out
