"""A fast contextual lexer for the SPEL+ grammar, plugged into Lark's LALR parser in place of its own.

Lark's contextual lexer runs one big alternation regex per token and builds each token through several Python
layers; on SPEL+ it took half of the parse time. This lexer produces the *same tokens* (tests/test_lang_parse.py
compares the two on the corpus) with one small regex per character class and dictionary look-ups:

* a word is read once; the parser state says what it may be (the grammar's contextual rule): CALL_NAME when
  glued to ``(`` and acceptable, else the keyword when the word is one and the state accepts it, else NAME;
* punctuation and operators map to the grammar's terminal names by their text;
* anything else (states that accept PAR_D, ARCH or LINE_INPUT, an unexpected character, ...) is handed to
  Lark's own lexer for that state, so rare cases and error reports are Lark's exactly.

The terminal names and keyword texts come from the compiled grammar (``lexer_conf.terminals``), so the grammar
file stays the one definition of the language.
"""
from __future__ import annotations

import re

from lark import Token
from lark.exceptions import UnexpectedCharacters, UnexpectedToken
from lark.lexer import Lexer, PatternStr

_WORD = re.compile(r"(?!\d)\w+\$?")
_SPACE = re.compile(r"[ \t\f\r\u00a0\u3000]*(?:'[^\n]*)?")  # the grammar's %ignore, and a comment
_NUMBER = re.compile(r"(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")
_TWO_CHAR_CMP = {"<>", "><", "<=", ">=", "=<", "=>"}
_PUNCT = {"+": "ADD_OP", "-": "ADD_OP", "*": "MUL_OP", "/": "MUL_OP", "<": "CMP_OP", ">": "CMP_OP"}
_HEX = re.compile(r"&H[0-9A-F]+", re.I)
_BIN = re.compile(r"&B[01]+", re.I)


class FastLexer(Lexer):
    """Wraps the Lark ContextualLexer ``ctx`` built for ``parse_table``; see the module docstring."""

    def __init__(self, ctx, parse_table, terminals):
        self.ctx = ctx
        self.states = parse_table.states
        by_name = {t.name: t for t in terminals}
        self.keywords: dict[str, str] = {}
        self.strings: dict[str, str] = {}
        for t in terminals:
            if isinstance(t.pattern, PatternStr):
                if _WORD.fullmatch(t.pattern.value):
                    self.keywords[t.pattern.value.lower()] = t.name
                else:
                    self.strings[t.pattern.value] = t.name
        call = by_name["CALL_NAME"].pattern.value
        m = re.match(r"\(\?!\(\?:([^)]*)\)\\\(\)", call)
        self.not_call = set(m.group(1).lower().split("|")) if m else set()
        self.nl = re.compile(by_name["_NL"].pattern.value)
        self.trailing_comma = re.compile(by_name["TRAILING_COMMA"].pattern.value)
        self.ignore_types = frozenset(ctx.root_lexer.ignore_types) if hasattr(ctx, "root_lexer") else frozenset()
        for name in ("NAME", "CALL_NAME", "NUMBER", "HEX", "BIN", "STRING", "EQ", "CARET", "CMP_OP", "ADD_OP",
                     "MUL_OP", "_NL", "TRAILING_COMMA"):
            assert name in by_name, f"grammar terminal {name} missing: update spel/syntax/lexer.py"
        # the priority-2 terminals that look like words (the grammar's ARCH, PAR_D, LINE_INPUT)
        self.special = [(n, re.compile(by_name[n].pattern.to_regexp())) for n in ("LINE_INPUT", "PAR_D", "ARCH")
                        if n in by_name]

    def lex(self, lexer_state, parser_state):
        text_slice = lexer_state.text
        text = getattr(text_slice, "text", text_slice)
        end = getattr(text_slice, "end", len(text))
        lc = lexer_state.line_ctr
        pos, line, line_start = lc.char_pos, lc.line, lc.line_start_pos
        states, state_stack = self.states, parser_state.state_stack
        keywords, strings, not_call = self.keywords, self.strings, self.not_call
        space_match, word_match, nl_match = _SPACE.match, _WORD.match, self.nl.match
        special = self.special
        dot = strings.get(".")
        while True:
            pos = space_match(text, pos).end()
            if pos >= end:
                lc.char_pos, lc.line, lc.line_start_pos = pos, line, line_start
                lc.column = pos - line_start + 1
                return
            state = state_stack[-1]
            accepts = states[state]
            ch = text[pos]
            col = pos - line_start + 1
            tok = None
            if ch == "\n" or ch == "\r":
                m = nl_match(text, pos)
                if m is not None and "_NL" in accepts:
                    value = m.group(0)
                    tok = Token("_NL", value, pos, line, col)
                    line += value.count("\n")
                    line_start = pos + value.rindex("\n") + 1
                    pos = m.end()
                    yield tok
                    continue
            elif ch.isalpha() or ch == "_":
                m = word_match(text, pos)
                if m is not None:
                    word = m.group(0)
                    stop = m.end()
                    low = word.lower()
                    typ = None
                    if stop < end and text[stop] == "(" and "CALL_NAME" in accepts and low not in not_call:
                        typ = "CALL_NAME"
                    elif low[0] in "cdl":  # C0-C7 (Arch), D n (parallel), Line Input: if the state takes them
                        for n, rx in special:
                            if n in accepts:
                                sm = rx.match(text, pos)
                                if sm is not None:
                                    typ, stop, word = n, sm.end(), sm.group(0)
                                    break
                    if typ is None:
                        typ = keywords.get(low)
                        if typ is None or typ not in accepts:
                            typ = "NAME" if "NAME" in accepts else None
                    if typ is not None:
                        tok = Token(typ, word, pos, line, col)
                        pos = stop
            elif "0" <= ch <= "9" or (ch == "." and pos + 1 < end and "0" <= text[pos + 1] <= "9"
                                      and dot not in accepts):  # ASCII digits only: "²".isdigit() is True
                if "NUMBER" in accepts:
                    m = _NUMBER.match(text, pos)
                    tok = Token("NUMBER", m.group(0), pos, line, col)
                    pos = m.end()
            elif ch == '"':
                stop = text.find('"', pos + 1)
                nl = text.find("\n", pos + 1)
                if stop > 0 and (nl < 0 or stop < nl) and "STRING" in accepts:
                    tok = Token("STRING", text[pos:stop + 1], pos, line, col)
                    pos = stop + 1
            elif ch == "&":
                two = text[pos:pos + 2].upper()
                if two in ("&H", "&B"):
                    typ = "HEX" if two == "&H" else "BIN"
                    m = (_HEX if typ == "HEX" else _BIN).match(text, pos)
                    if m is not None and typ in accepts:
                        tok = Token(typ, m.group(0), pos, line, col)
                        pos = m.end()
            else:
                two = text[pos:pos + 2]
                if two in _TWO_CHAR_CMP and "CMP_OP" in accepts:
                    tok = Token("CMP_OP", two, pos, line, col)
                    pos += 2
                elif ch == "," and "TRAILING_COMMA" in accepts and (m := self.trailing_comma.match(text, pos)):
                    tok = Token("TRAILING_COMMA", m.group(0), pos, line, col)
                    pos = m.end()
                else:
                    typ = _PUNCT.get(ch) or strings.get(ch)
                    if typ is not None and typ in accepts:
                        tok = Token(typ, ch, pos, line, col)
                        pos += 1
            if tok is None:  # a rare state or an unexpected character: Lark's own lexer decides
                lc.char_pos, lc.line, lc.line_start_pos = pos, line, line_start
                lc.column = col
                tok = self._lark_token(lexer_state, parser_state, state)
                if tok is None:
                    return
                pos, line, line_start = lc.char_pos, lc.line, lc.line_start_pos
            yield tok

    def _lark_token(self, lexer_state, parser_state, state):
        """One token from Lark's contextual lexer for ``state`` (errors exactly as Lark reports them)."""
        lexer = self.ctx.lexers[state]
        try:
            return lexer.next_token(lexer_state, parser_state)
        except EOFError:
            return None
        except UnexpectedCharacters as e:
            try:
                last_token = lexer_state.last_token
                token = self.ctx.root_lexer.next_token(lexer_state, parser_state)
                raise UnexpectedToken(token, e.allowed, state=parser_state, token_history=[last_token],
                                      terminals_by_name=self.ctx.root_lexer.terminals_by_name)
            except UnexpectedCharacters:
                raise e from None


def install(lark_parser) -> None:
    """Replace the contextual lexer of an LALR ``Lark`` instance by :class:`FastLexer`."""
    frontend = lark_parser.parser
    ctx = frontend.lexer
    frontend.lexer = FastLexer(ctx, frontend.parser._parse_table, lark_parser.terminals)


class FastLALR:
    """Lark's LALR(1) loop over Lark's own parse table and callbacks, fused with :class:`FastLexer`.

    The table is copied once with each reduce action replaced by ``(size, callback, goto name)``, so a
    reduction hashes no Rule object; shifts append the token (the grammar has no terminal callbacks). The
    result and the errors (UnexpectedToken, UnexpectedCharacters) are Lark's.
    """

    def __init__(self, lark_parser):
        from lark.lexer import LexerState
        from lark.parsers.lalr_analysis import Shift
        from lark.parsers.lalr_parser_state import ParseConf, ParserState

        frontend = lark_parser.parser
        self.lexer = frontend.lexer
        assert isinstance(self.lexer, FastLexer), "install() the FastLexer first"
        inner = frontend.parser.parser  # lark.parsers.lalr_parser._Parser
        table, callbacks = inner.parse_table, inner.callbacks
        assert not any(isinstance(k, str) for k in callbacks), "terminal callbacks are not supported"
        self.table, self.callbacks = table, callbacks
        self.start_state = table.start_states["start"]
        self.end_state = table.end_states["start"]
        self.states = {}
        for state, row in table.states.items():
            new = {}
            for term, (action, arg) in row.items():
                if action is Shift:
                    new[term] = (True, arg)
                else:
                    new[term] = (False, (len(arg.expansion), callbacks[arg], str(arg.origin.name)))
            self.states[state] = new
        self._LexerState, self._ParseConf, self._ParserState = LexerState, ParseConf, ParserState

    def parse(self, text: str):
        from lark.utils import TextSlice

        conf = self._ParseConf(self.table, self.callbacks, "start")
        pstate = self._ParserState(conf, None)
        lstate = self._LexerState(TextSlice.cast_from(text))
        state_stack, value_stack = pstate.state_stack, pstate.value_stack
        states, end_state = self.states, self.end_state
        token = None
        for token in self.lexer.lex(lstate, pstate):
            ttype = token.type
            while True:
                row = states[state_stack[-1]]
                entry = row.get(ttype)
                if entry is None:
                    raise UnexpectedToken(token, {s for s in row if s.isupper()}, state=pstate)
                shift, arg = entry
                if shift:
                    state_stack.append(arg)
                    value_stack.append(token)
                    break
                size, callback, origin = arg
                if size:
                    s = value_stack[-size:]
                    del state_stack[-size:]
                    del value_stack[-size:]
                else:
                    s = []
                value_stack.append(callback(s))
                state_stack.append(states[state_stack[-1]][origin][1])
        end = Token.new_borrow_pos("$END", "", token) if token is not None else Token("$END", "", 0, 1, 1)
        while True:
            row = states[state_stack[-1]]
            entry = row.get("$END")
            if entry is None:
                raise UnexpectedToken(end, {s for s in row if s.isupper()}, state=pstate)
            shift, arg = entry
            if shift:  # pragma: no cover - $END is never shifted in an LALR table
                raise UnexpectedToken(end, set(), state=pstate)
            size, callback, origin = arg
            if size:
                s = value_stack[-size:]
                del state_stack[-size:]
                del value_stack[-size:]
            else:
                s = []
            value = callback(s)
            state_stack.append(states[state_stack[-1]][origin][1])
            value_stack.append(value)
            if state_stack[-1] == end_state:
                return value_stack[-1]
