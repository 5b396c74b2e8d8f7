"""The script language (toolkit.execute.script) against BT.CPP 4.10's behaviour.

Most cases restate BT.CPP's tests/script_parser_test.cpp as behaviour; the
rest pin down rules read from operators.hpp and safe_any.hpp (what is a double,
what is an error and when).
"""

from __future__ import annotations

import math

import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

from toolkit.execute.script import (Script, ScriptRuntimeError, ScriptSyntaxError, check_script,
                                    parse_script, to_bool)


# ---------------------------------------------------------------- a tiny blackboard

class FakeEntry:
    def __init__(self, value=None, type_name=None):
        self.value = value
        self.type_name = type_name
        self.writes = 0


class FakeEnv:
    """Dict-backed environment; '@name' lives in a separate root scope."""

    def __init__(self, enums=None, **values):
        self.enums = dict(enums or {})
        self.local: dict[str, FakeEntry] = {}
        self.root: dict[str, FakeEntry] = {}
        for name, value in values.items():
            self.local[name] = FakeEntry(value)

    def _scope(self, name):
        return (self.root, name[1:]) if name.startswith("@") else (self.local, name)

    def declare(self, name, type_name, value=None):
        scope, key = self._scope(name)
        scope[key] = FakeEntry(value, type_name)
        return scope[key]

    def find(self, name):
        scope, key = self._scope(name)
        return scope.get(key)

    def create(self, name):
        scope, key = self._scope(name)
        scope[key] = FakeEntry()
        return scope[key]

    def write(self, entry, value):
        entry.value = value
        entry.writes += 1

    def get(self, name):
        return self.find(name).value


def run(code, env=None):
    return parse_script(code).evaluate(env if env is not None else FakeEnv())


def runtime_error(code, env=None) -> str:
    with pytest.raises(ScriptRuntimeError) as caught:
        run(code, env)
    return caught.value.message


def syntax_error(code) -> ScriptSyntaxError:
    with pytest.raises(ScriptSyntaxError) as caught:
        parse_script(code)
    return caught.value


def same(value, expected):
    """Equal *and* of the same Python type (int vs float vs bool matters here)."""
    return type(value) is type(expected) and value == expected


# ---------------------------------------------------------------- literals and tokens

@pytest.mark.parametrize("code, expected", [
    ("628", 628), ("0x100", 256), ("0X100", 256), ("0xff", 255),
    ("3.14", 3.14), ("3.14e2", 314.0), ("3.14e-2", 0.0314), ("3e2", 300.0), ("3e-2", 0.03),
    ("3E+2", 300.0), ("'hello world '", "hello world "), ("''", ""),
    ("true", 1.0), ("false", 0.0),            # boolean literals are doubles
    ("-628", -628.0), ("-3.14", -3.14),       # unary minus always gives a double
    ("99999999999999999999", 0),              # int64 overflow reads as 0, as from_chars leaves it
    ("0x8000000000000000", 0),
    ("9223372036854775807", 9223372036854775807),
])
def test_literals(code, expected):
    assert same(run(code), expected)


@pytest.mark.parametrize("code", [
    "0X100g", "0X100.", "3foo", "65.", "65.43foo", "'hello", "0x", "0xG", "3e", "3e+",
    "", "   ", "\t\n\r", ";", ";;", '"double"', "a := 1 #", "1 +", "(1 + 2", "1 ? 2",
    "a := ", "* 2", ".5", "1.5.3", "\f1", "1e999", "1e-400", "x := \u00e9",
])
def test_invalid_scripts(code):
    err = syntax_error(code)
    assert isinstance(err.message, str) and err.message
    assert 0 <= err.position <= len(code)
    assert check_script(code) is not None


@pytest.mark.parametrize("code, position", [
    ("a := 3foo", 5), ("(1 + 2", 6), ("1 ? 2", 5), ("x = 'abc", 4), ("a := 1; $", 8),
    ("a := 1;; )", 9),
])
def test_syntax_error_positions(code, position):
    assert syntax_error(code).position == position


@pytest.mark.parametrize("code", [
    "foo", "A:=0; A!=-1", "A:=0; A>-1", "a:=1;;; b:=2;;", "a := 1 b := 2", "3 = 4",
    "'hello' = 'world'", "x := 65..66", "@root_var := 1", "@", "True", "_private",
])
def test_valid_scripts(code):
    assert check_script(code) is None
    assert isinstance(parse_script(code), Script)


def test_empty_script_is_a_syntax_error():
    assert "empty" in syntax_error("  ").message


def test_unknown_variable_fails_only_when_run():
    assert "foo" in runtime_error("foo")


def test_concat_right_after_an_integer():
    env = FakeEnv()
    assert run("A:='65'; B:='66'; A..B", env) == "6566"
    assert run("65..66") is None              # two numbers: empty result
    assert run("'x'..65..'y'") == "x65y"


def test_large_invalid_script_does_not_crash():  # BT.CPP issue 923
    chunk = ("+6e66>6666.6+66\r6>6;6e62=6+6e66>66666'; en';o';o'; en'; "
             "\x7fn\x7fr;6.6+66.H>6+6\x806\x1e;@e66")
    assert check_script(chunk * 10) is not None


def test_deep_nesting_is_a_syntax_error_not_a_crash():
    assert check_script("(" * 5000 + "1" + ")" * 5000) is not None


def test_long_left_associative_chain_evaluates():
    assert run("+".join(["1"] * 5000)) == 5000.0


def test_parse_is_cached_and_scripts_are_reusable():
    first = parse_script("x := 1")
    assert parse_script("x := 1") is first
    assert first.source == "x := 1"
    a, b = FakeEnv(), FakeEnv()
    first.evaluate(a)
    first.evaluate(b)
    assert a.get("x") == b.get("x") == 1


# ---------------------------------------------------------------- Equations (script_parser_test)

@pytest.fixture
def eq_env():
    env = FakeEnv()
    assert run("x:= 3; y:=5; x+y", env) == 8.0
    return env


def test_equations_arithmetic(eq_env):
    env = eq_env
    assert set(env.local) == {"x", "y"}
    assert same(env.get("x"), 3) and same(env.get("y"), 5)
    # compound assignments compute in double but the entry stays an integer
    assert same(run("x+=1", env), 4) and same(env.get("x"), 4)
    assert same(run("x += 1", env), 5)
    assert same(run("x-=1", env), 4)
    assert same(run("x -= 1", env), 3)
    assert same(run("x*=2", env), 6)
    assert same(run("-x", env), -6.0)
    assert same(run("x/=2", env), 3)
    assert same(run("y", env), 5)
    assert run("y/2", env) == 2.5
    assert run("y*2", env) == 10.0
    assert run("y-x", env) == 2.0
    assert same(run("y & x", env), float(5 & 3))
    assert same(run("y | x", env), float(5 | 3))
    assert same(run("y ^ x", env), float(5 ^ 3))
    assert "integer" in runtime_error("y ^ 5.1", env)


def test_equations_strings_and_types(eq_env):
    env = eq_env
    assert run("A:='hello'; B:=' '; C:='world'; A+B+C", env) == "hello world"
    assert len(env.local) == 5
    assert run("A= '   right'; B= ' center '; C= 'left    '  ", env) == "left    "
    assert (env.get("A"), env.get("B"), env.get("C")) == ("   right", " center ", "left    ")
    # an entry keeps its type once it holds a value
    for code in ("x=A", "x='msg'", "A=1.0"):
        runtime_error(code, env)
    assert env.get("x") == 3 and env.get("A") == "   right"
    # only a variable can be assigned
    for code in (" 'hello' = 'world' ", " 'hello' = 2.0 ", " 3.0 = 2.0 "):
        assert "not a blackboard entry" in runtime_error(code, env)
    # '=' never creates
    message = runtime_error("new_var=69", env)
    assert "new_var" in message and ":=" in message
    assert "new_var" not in env.local


def test_equations_comparisons(eq_env):
    env = eq_env
    for code, expected in [
        ("x < y", 1.0), ("y > x", 1.0), ("y != x", 1.0), ("y == x", 0.0),
        (" 'hello' == 'hello'", 1.0), (" 'hello' != 'world'", 1.0),
        (" 'hello' < 'world'", 1.0), (" 'hello' > 'world'", 0.0),
        ("x > y", 0.0), ("y < x", 0.0), ("y == 5", 1.0), ("x == 3", 1.0),
        ("(y == x) && (x == 3)", 0.0), ("(y == x) || (x == 3)", 1.0),
        (" y == x  &&  x == 3 ", 0.0), (" y == x  ||  x == 3 ", 1.0),
    ]:
        assert same(run(code, env), expected), code
    assert run("y == x ? 'T' : 'F'", env) == "F"
    assert run("y != x ? 'T' : 'F'", env) == "T"
    assert run(" 'true' ", env) == "true"
    # a string next to a number is read as a number
    assert run(" par1:='3'; par2:=3; par1==par2", env) == 1.0
    assert run(" par1:='3'; par2:=4; par1!=par2", env) == 1.0


def test_equations_booleans():
    env = FakeEnv()
    run("v1:= true; v2:= false", env)
    assert same(env.get("v1"), 1.0) and same(env.get("v2"), 0.0)
    assert run(" v2 = true ", env) == 1.0
    assert run(" v2 = !false ", env) == 1.0
    assert run(" v2 = !v2 ", env) == 0.0
    assert run("v1 && v2", env) == 0.0
    assert run("v1 || v2", env) == 1.0


def test_not_initialized_entry():
    env = FakeEnv()
    env.declare("x", "unsigned")
    for code in ("x < 0", "x == 0", "x > 0", "x + 1", "x += 1", "1 - x", "-x", "x ? 1 : 2"):
        runtime_error(code, env)
    assert "left" in runtime_error("x + 1", env) and "right" in runtime_error("1 + x", env)
    assert run("x", env) is None  # an existing, empty entry reads as an empty value


# ---------------------------------------------------------------- enums

COLORS = {"RED": 1, "BLUE": 3, "GREEN": 5}


def test_enums_basic():
    env = FakeEnv(COLORS)
    run("A:=RED; B:=RED; C:=BLUE", env)
    assert run("A==B", env) == 1.0 and run("A!=C", env) == 1.0
    assert same(env.get("A"), 1.0) and same(env.get("C"), 3.0)  # enum names evaluate to doubles
    run("answer := THE_ANSWER", FakeEnv({"THE_ANSWER": 42}))


def test_enum_names_in_strings_compare_with_numbers():
    env = FakeEnv(COLORS)
    assert run("c := 'BLUE'; c == BLUE", env) == 1.0
    assert run("c == 3", env) == 1.0
    assert run("'GREEN' > RED", env) == 1.0
    assert "PURPLE" in runtime_error("'PURPLE' == RED", env)


def test_enum_string_assigned_to_number_entry():  # BT.CPP gtest_enums SubtreeRemapping
    env = FakeEnv({"NO_FAULT": 0, "LOW_BATTERY": 1})
    run("fault_status := NO_FAULT; trigger := 'LOW_BATTERY'", env)
    run("fault_status = trigger", env)
    assert same(env.get("fault_status"), 1.0)


def test_enum_takes_priority_over_a_variable():
    env = FakeEnv(COLORS, RED=0)
    assert run("RED", env) == 1.0
    run("RED := 7", env)        # the target of an assignment is always an entry
    assert env.get("RED") == 7 and run("RED", env) == 1.0


def test_skip_if_on_a_bool_entry():  # BT.CPP Enums_Issue_523, Issue595
    env = FakeEnv(isLowBattery=True, find_enemy=0)
    assert to_bool(run("!isLowBattery", env)) is False
    assert to_bool(run("find_enemy==0", env)) is True


# ---------------------------------------------------------------- precedence and associativity

@pytest.mark.parametrize("code, expected", [
    ("5 - 2 + 1", 4.0), ("10 - 3 - 2", 5.0), ("2 + 3 - 1", 4.0), ("12 / 3 / 2", 2.0),
    ("12 / 3 * 2", 8.0), ("2 + 3 * 4 - 1", 13.0), ("(2 + 3) * 4", 20.0), ("2 * (3 + 4)", 14.0),
    ("6 | 3 & 5", 7.0), ("true && (6 | 0)", 1.0), ("false || true && true", 1.0),
    ("false && true || true", 1.0),
    ("1 & 3 == 1", 1.0),            # & binds tighter than == (unlike C)
    ("!0 * 5", 5.0),                # prefix operators bind tighter than *
    ("-2 - -3", 1.0), ("10 + -3", 7.0), ("-(3 + 2)", -5.0),
    ("1 < 2 < 3", 1.0), ("3 > 2 > 1", 1.0), ("1 < 2 > 3", 0.0), ("5 == 5 == 5", 1.0),
    ("5 == 5 != 3", 1.0), ("1 <= 2 <= 3", 1.0), ("3 >= 2 >= 1", 1.0), ("3 > 2 < 1", 0.0),
    ("1 + 1 == 2 && 3 > 2", 1.0),
    ("!true", 0.0), ("!false", 1.0), ("!!true", 1.0), ("~0", -1.0), ("~5", -6.0), ("~1.5", -2.0),
    ("true ? 1 : 2", 1), ("false ? 1 : 2", 2), ("true ? 2 + 3 : 10", 5.0),
    ("false ? 10 : 2 + 3", 5.0), ("3 > 2 ? 'yes' : 'no'", "yes"), ("3 < 2 ? 'yes' : 'no'", "no"),
    ("false ? 1 : true ? 2 : 3", 2), ("true ? false ? 1 : 2 : 3", 2),
    ("'5' ? 1 : 2", 1),             # the condition is read as a number
    ("0.0 ? 1 : 2", 2),
    ("'A' .. ' ' .. 'B'", "A B"),
])
def test_operators(code, expected):
    assert same(run(code), expected), code


def test_compare_with_negative_number():  # BT.CPP issue 832
    env = FakeEnv()
    assert run("A:=0; A!=-1", env) == 1.0
    assert run("A:=-1; A!=-1", env) == 0.0
    assert run("A:=0; A==-1", env) == 0.0
    assert run("A:=0; A>-1", env) == 1.0
    assert run("A:=0; A<-1", env) == 0.0


def test_assignment_chains_and_ternary_values():
    env = FakeEnv()
    assert run("a := b := 4", env) == 4 and env.get("a") == env.get("b") == 4
    assert run("c := a > 3 ? 'big' : 'small'", env) == "big"
    assert run("a > 3 ? (d := 1) : (d := 2); d", env) == 1
    # the else branch cannot hold a bare assignment: '=' is left over
    assert check_script("true ? 1 : e = 2") is not None


def test_multiple_statements_and_result():
    env = FakeEnv()
    run("a:=1;;; b:=2;;", env)
    assert (env.get("a"), env.get("b")) == (1, 2)
    assert run("a:=10; b:=20; a+b", env) == 30.0
    assert run("a := 1 b := 2 a", env) == 1     # semicolons are optional
    assert run("A:=5;\nB:=6", env) is not None and env.get("B") == 6


# ---------------------------------------------------------------- operator details

def test_logic_operators_need_bool_like_operands_and_do_not_short_circuit():
    env = FakeEnv()
    assert "&&" in runtime_error("2 && 1", env)       # an integer must be 0 or 1
    assert run("(1 + 1) && 1", env) == 1.0            # a double is true when non-zero
    assert run("1 && 0", env) == 0.0
    assert run("false && (k := 1)", env) == 0.0
    assert env.get("k") == 1                          # the right side still ran
    runtime_error("'a' || true", env)


def test_string_operators():
    assert run("'a' + 'b'") == "ab"
    assert run("'n=' .. 1.5") == "n=1.500000"          # std::to_string of a double
    assert run("'n=' .. 3") == "n=3"
    assert run("'n=' .. (1 + 2)") == "n=3.000000"
    assert run("2 .. 'x'") == "2x"
    for code in ("'a' + 1", "1 + 'a'", "'a' - 'b'", "'a' * 2", "'a' & 'b'", "-'a'", "!'a'", "~'a'"):
        runtime_error(code)


def test_number_comparisons():
    assert run("1.0 == 1.0000001") == 1.0               # FLT_EPSILON tolerance
    assert run("1.0 == 1.00001") == 0.0
    assert run("1.0 < 1.0000001") == 1.0                # ordering is exact
    assert run("1/0 == 1/0") == 0.0                     # inf - inf is nan: never "same"
    assert run("n := 0.0/0.0; n < 1") == 1.0            # computed as !(n >= 1)
    assert run("n := 0.0/0.0; n == n") == 0.0
    assert run("1/0") == math.inf and run("-1/0") == -math.inf
    assert math.isnan(run("0/0"))


def test_string_number_comparisons():
    assert run("'12abc' == 12") == 1.0                  # from_chars reads a prefix
    assert run("'true' == 1") == 1.0 and run("0 == 'false'") == 1.0
    assert run("'2.5' > 2") == 1.0
    assert run("'b' > 'a'") == 1.0 and run("'ab' < 'abc'") == 1.0 and run("'B' < 'a'") == 1.0
    for code in ("'abc' == 1", "' 1' == 1", "'+1' == 1", "'' == 0"):
        runtime_error(code)


def test_comparison_with_unsupported_value():
    env = FakeEnv(obj=object())
    assert "compare" in runtime_error("obj == 1", env)
    runtime_error("obj + 1", env)


def test_bitwise_rules():
    assert run("12 & 10") == 8.0 and run("12 | 3") == 15.0 and run("12 ^ 10") == 6.0
    assert run("4.0 & 6") == 4.0                        # an integral double is fine
    runtime_error("4.5 & 6")
    runtime_error("0x7FFFFFFFFFFFFFFF & 1")             # too big to pass through a double
    assert "range" in runtime_error("~(1e19)")


def test_ternary_condition_rules():
    runtime_error("'' ? 1 : 2")
    runtime_error("'yes' ? 1 : 2")
    env = FakeEnv()
    env.declare("e", None)
    runtime_error("e ? 1 : 2", env)
    assert run("1 ? 'then' : undefined_name") == "then"  # only one branch runs


# ---------------------------------------------------------------- assignment rules

def test_create_happens_before_the_right_side_runs():
    env = FakeEnv()
    runtime_error("z := z", env)
    assert "z" in env.local and env.get("z") is None
    runtime_error("w := missing", env)
    assert "w" in env.local
    runtime_error("q = missing", env)
    assert "q" not in env.local


def test_compound_assignment_rules():
    env = FakeEnv()
    assert run("s := 'a'; s += 'b'", env) == "ab"
    assert "string" in runtime_error("s -= 'b'", env)
    assert "number" in runtime_error("s += 1", env)
    runtime_error("n := 1; n += 'x'", env)              # '1x' cannot go back into an int
    assert env.get("n") == 1
    runtime_error("i := 3; i /= 2", env)                # 1.5 is not an integer
    assert run("d := 3.0; d /= 2", env) == 1.5
    assert run("d *= 0; d", env) == 0.0
    assert ":=" in runtime_error("missing += 1", env)
    env.declare("empty", "int")
    assert "left" in runtime_error("empty += 1", env)
    assert "right" in runtime_error("d += empty", env)


def test_int_entry_rules():
    env = FakeEnv()
    env.declare("i", "int", 5)
    assert same(run("i = 2.0", env), 2)
    runtime_error("i = 2.5", env)
    assert same(run("i = '7'", env), 7)                  # the int converter parses strings
    assert same(run("i = '3.5'", env), 3)                # ... reading a prefix, as from_chars does
    runtime_error("i = 'abc'", env)
    runtime_error("i = 'true'", env)
    runtime_error("i = '3000000000'", env)              # int is 32 bits
    assert env.get("i") == 3


def test_empty_typed_entry_takes_any_non_string_value():
    env = FakeEnv()
    env.declare("i", "int")
    assert same(run("i := 2.5", env), 2.5)               # BT.CPP copies into an empty entry
    env.declare("j", "int")
    assert same(run("j := '42'", env), 42)               # but strings go through the converter
    env.declare("u", "unsigned")
    runtime_error("u = '-1'", env)


def test_string_bool_double_entries():
    env = FakeEnv()
    env.declare("s", "string", "a")
    runtime_error("s = 5", env)
    assert run("s = 'b'", env) == "b"
    env.declare("b", "bool", True)
    assert same(run("b = 0", env), False)
    assert same(run("b = 'true'", env), True)
    assert same(run("b = 1.0", env), True)
    runtime_error("b = 'yes'", env)
    env.declare("d", "double", 1.5)
    assert same(run("d = 2", env), 2.0)
    assert same(run("d = '2.5'", env), 2.5)
    env.declare("st", "NodeStatus")
    assert run("st = 'SUCCESS'", env) == "SUCCESS"
    runtime_error("st = 'DONE'", env)
    env.declare("pose", "Pose2D")
    assert run("pose := '1;2;3'", env) == "1;2;3"      # domain types are kept as strings


def test_untyped_entry_rules():
    env = FakeEnv(COLORS)
    assert same(run("n := 4; n = BLUE", env), 3)         # enum double stored back into the int
    assert same(run("n = '6'", env), 6.0)                # a string replaces it with a double
    assert same(run("n = 'true'", env), 1.0)
    assert same(run("n = 'GREEN'", env), 5.0)
    runtime_error("n = 'hello'", env)
    assert same(run("t := 'x'; t = 'y'", env), "y")
    runtime_error("t = 1", env)


def test_writes_bump_the_entry_once_per_assignment():
    env = FakeEnv()
    run("a := 1; a += 1; a = 5", env)
    assert env.find("a").writes == 3
    runtime_error("a = 'bad'", env)
    assert env.find("a").writes == 3


def test_root_blackboard_names_go_through_the_env():
    env = FakeEnv()
    run("@var := 3; local := @var + 1", env)
    assert env.root["var"].value == 3 and env.get("local") == 4.0
    parsed = parse_script("@var := 3; local := @var + 1")
    assert parsed.variables_read() == {"@var"}
    assert parsed.variables_written() == {"@var", "local"}


def test_env_failures_become_runtime_errors():
    class Refusing(FakeEnv):
        def write(self, entry, value):
            raise ValueError("entry is read-only")
    assert "read-only" in runtime_error("x := 1", Refusing())


def test_errors_carry_the_script():
    with pytest.raises(ScriptRuntimeError) as caught:
        run("a := 1; b")
    assert caught.value.script == "a := 1; b"


# ---------------------------------------------------------------- static analysis

def test_variables_read_and_written():
    parsed = parse_script("a := b + c; d += 1; e = RED ? f : g; h == i; 'str'; -j")
    assert parsed.variables_written() == {"a", "d", "e"}
    assert parsed.variables_read() == {"b", "c", "d", "RED", "f", "g", "h", "i", "j"}
    assert "RED" not in parsed.variables_read(enums=COLORS)


# ---------------------------------------------------------------- to_bool (Any::cast<bool>)

@pytest.mark.parametrize("value, expected", [
    (1.0, True), (0.0, False), (-0.5, True), (math.nan, True), (1, True), (0, False),
    (True, True), (False, False),
])
def test_to_bool(value, expected):
    assert to_bool(value) is expected


@pytest.mark.parametrize("value", [2, -1, "true", "", None, object()])
def test_to_bool_refuses(value):
    with pytest.raises(ScriptRuntimeError):
        to_bool(value)


def test_condition_results():
    env = FakeEnv(int_val=42, dbl_val=3.5, output=69, my_state="ACTIVE")
    assert to_bool(run(" int_val + 1 == 43 ", env)) is True
    assert to_bool(run(" dbl_val > 3.0 ", env)) is True
    assert to_bool(run(" output==69 && my_state=='ACTIVE' ", env)) is True
    assert to_bool(run("true", env)) is True
    with pytest.raises(ScriptRuntimeError):
        to_bool(run("my_state", env))                   # a string result is not a condition
    with pytest.raises(ScriptRuntimeError):
        to_bool(run("int_val", env))                    # nor an integer other than 0/1


# ---------------------------------------------------------------- properties

small_ints = st.integers(min_value=-(2**31), max_value=2**31)


@settings(max_examples=150, deadline=None)
@given(small_ints, small_ints, st.sampled_from(["+", "-", "*", "/"]))
def test_arithmetic_agrees_with_python(a, b, op):
    if op == "/" and b == 0:
        return
    expected = {"+": lambda: a + b, "-": lambda: a - b, "*": lambda: a * b, "/": lambda: a / b}[op]()
    result = run(f"({a}) {op} ({b})")
    assert isinstance(result, float)
    assert result == float(expected)


@settings(max_examples=100, deadline=None)
@given(st.integers(0, 2**40), st.integers(0, 2**40), st.sampled_from(["&", "|", "^"]))
def test_bitwise_agrees_with_python(a, b, op):
    expected = {"&": a & b, "|": a | b, "^": a ^ b}[op]
    assert run(f"{a} {op} {b}") == float(expected)


@settings(max_examples=100, deadline=None)
@given(st.lists(small_ints, min_size=2, max_size=5),
       st.lists(st.sampled_from(["<", "<=", ">", ">=", "==", "!="]), min_size=4, max_size=4))
def test_chained_comparisons_agree_with_python(numbers, ops):
    code = str(numbers[0])
    python = str(numbers[0])
    for n, op in zip(numbers[1:], ops):
        code += f" {op} ({n})"
        python += f" {op} ({n})"
    assert run(code) == (1.0 if eval(python) else 0.0)


@settings(max_examples=100, deadline=None)
@given(st.text(alphabet=st.characters(blacklist_characters="'"), max_size=20),
       st.text(alphabet=st.characters(blacklist_characters="'"), max_size=20))
def test_concat_joins_strings(left, right):
    env = FakeEnv()
    assert run(f"x := '{left}'; x .. '{right}'", env) == left + right
    assert run(f"x + '{right}' == '{left + right}'", env) == 1.0


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(max_size=40))
def test_parse_only_raises_syntax_errors(text):
    try:
        parsed = parse_script(text)
    except ScriptSyntaxError as err:
        assert 0 <= err.position <= len(text)
    else:
        assert parsed.statements


SCRIPT_ALPHABET = "ab12 .+-*/=:;?()'<>!&|^~@eRx0"


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.text(alphabet=SCRIPT_ALPHABET, max_size=30))
def test_evaluation_only_raises_script_errors(text):
    try:
        parsed = parse_script(text)
    except ScriptSyntaxError:
        return
    env = FakeEnv({"RED": 1}, a=2, b="3", x=1.5, e=True)
    try:
        parsed.evaluate(env)
    except ScriptRuntimeError as err:
        assert err.message
    parsed.variables_read()
    parsed.variables_written()
