//! A small JSON reader for the few documents sonarmap reads: simulated scenes and session files.
//!
//! Why not serde_json's deserializer: each type read through it is a separate copy of its
//! parser, its visitors and its messages, and the page's module carried about 14 kB (gzipped) of
//! them for two documents. Here the text is parsed once into a [`Value`] tree (strings borrowed
//! when they hold no escape, numbers kept as their text), and each document reads its fields
//! from the tree by hand ([`Value::fields`]), with serde's wording for what is wrong (unknown,
//! missing or duplicate field, invalid type, invalid length) and the line and column of the
//! value at fault. Numbers are read with [`crate::numfmt::parse_f64`] (correctly rounded, the
//! same bits in the page and the CLI); integers from their digits. Writing JSON stays serde's.

use std::borrow::Cow;
use std::fmt;

use crate::numfmt::parse_f64;

/// Arrays and objects may nest this deep (serde_json's limit too): deeper is refused, not a
/// stack overflow.
pub const MAX_DEPTH: usize = 128;

/// A parsed JSON value and where it ends in the text (for messages).
#[derive(Clone, Debug, PartialEq)]
pub struct Value<'a> {
    /// What the value is.
    pub json: Json<'a>,
    /// The byte offset just after the value.
    pub at: usize,
}

/// The kinds of JSON value.
#[derive(Clone, Debug, PartialEq)]
pub enum Json<'a> {
    /// `null`.
    Null,
    /// `true` or `false`.
    Bool(bool),
    /// A number, as written (valid JSON number syntax).
    Number(&'a str),
    /// A string, unescaped.
    String(Cow<'a, str>),
    /// An array.
    Array(Vec<Value<'a>>),
    /// An object's keys and values, in order (repeated keys kept: readers refuse them).
    Object(Vec<(Cow<'a, str>, Value<'a>)>),
}

/// What is wrong with a document, and the byte offset where.
#[derive(Clone, Debug, PartialEq)]
pub struct JsonError {
    /// serde's wording of the problem.
    pub message: String,
    /// The byte offset in the text.
    pub at: usize,
}

impl JsonError {
    /// A problem at byte offset `at`.
    pub fn new(at: usize, message: impl Into<String>) -> JsonError {
        JsonError { message: message.into(), at }
    }

    /// The message with the line and column (1-based) of the offset in `text`, as serde_json
    /// puts them: `missing field `x` at line 1 column 12`.
    pub fn located(&self, text: &str) -> String {
        let before = &text.as_bytes()[..self.at.min(text.len())];
        let line = 1 + before.iter().filter(|&&b| b == b'\n').count();
        let column = before.len() - before.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
        format!("{} at line {line} column {column}", self.message)
    }
}

impl fmt::Display for JsonError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at byte {}", self.message, self.at)
    }
}

impl std::error::Error for JsonError {}

/// Parses a whole document (whitespace around it allowed, nothing else after it).
pub fn parse(text: &str) -> Result<Value<'_>, JsonError> {
    let mut p = Parser { text, s: text.as_bytes(), i: 0 };
    let v = p.value(0)?;
    p.ws();
    if p.i < p.s.len() {
        return Err(p.err("trailing characters"));
    }
    Ok(v)
}

struct Parser<'a> {
    text: &'a str,
    s: &'a [u8],
    i: usize,
}

impl<'a> Parser<'a> {
    fn err(&self, message: &str) -> JsonError {
        JsonError::new(self.i, message)
    }

    fn ws(&mut self) {
        while matches!(self.s.get(self.i), Some(b' ' | b'\n' | b'\r' | b'\t')) {
            self.i += 1;
        }
    }

    fn value(&mut self, depth: usize) -> Result<Value<'a>, JsonError> {
        self.ws();
        let json = match self.s.get(self.i) {
            None => return Err(self.err("EOF while parsing a value")),
            Some(b'{' | b'[') if depth >= MAX_DEPTH => return Err(self.err("recursion limit exceeded")),
            Some(b'{') => self.object(depth)?,
            Some(b'[') => self.array(depth)?,
            Some(b'"') => Json::String(self.string()?),
            Some(b't') => self.word("true", Json::Bool(true))?,
            Some(b'f') => self.word("false", Json::Bool(false))?,
            Some(b'n') => self.word("null", Json::Null)?,
            Some(b'-' | b'0'..=b'9') => Json::Number(self.number()?),
            Some(_) => return Err(self.err("expected value")),
        };
        Ok(Value { json, at: self.i })
    }

    fn word(&mut self, word: &str, json: Json<'a>) -> Result<Json<'a>, JsonError> {
        if self.s[self.i..].starts_with(word.as_bytes()) {
            self.i += word.len();
            Ok(json)
        } else {
            Err(self.err("expected ident"))
        }
    }

    /// After the opening `[` or `{`: the next item's start, or the closing `close`.
    fn more(&mut self, close: u8, first: bool, eof: &str) -> Result<bool, JsonError> {
        self.ws();
        match self.s.get(self.i) {
            Some(&c) if c == close => {
                self.i += 1;
                Ok(false)
            }
            Some(b',') if !first => {
                self.i += 1;
                Ok(true)
            }
            None => Err(self.err(eof)),
            Some(_) if first => Ok(true),
            Some(_) => Err(self.err(if close == b']' { "expected `,` or `]`" } else { "expected `,` or `}`" })),
        }
    }

    fn array(&mut self, depth: usize) -> Result<Json<'a>, JsonError> {
        self.i += 1;
        let mut items = Vec::new();
        while self.more(b']', items.is_empty(), "EOF while parsing a list")? {
            items.push(self.value(depth + 1)?);
        }
        Ok(Json::Array(items))
    }

    fn object(&mut self, depth: usize) -> Result<Json<'a>, JsonError> {
        self.i += 1;
        let mut fields = Vec::new();
        while self.more(b'}', fields.is_empty(), "EOF while parsing an object")? {
            self.ws();
            match self.s.get(self.i) {
                Some(b'"') => {}
                None => return Err(self.err("EOF while parsing an object")),
                Some(_) => return Err(self.err("key must be a string")),
            }
            let key = self.string()?;
            self.ws();
            if self.s.get(self.i) != Some(&b':') {
                return Err(self.err(if self.i >= self.s.len() {
                    "EOF while parsing an object"
                } else {
                    "expected `:`"
                }));
            }
            self.i += 1;
            fields.push((key, self.value(depth + 1)?));
        }
        Ok(Json::Object(fields))
    }

    fn digits(&mut self) -> usize {
        let start = self.i;
        while matches!(self.s.get(self.i), Some(b'0'..=b'9')) {
            self.i += 1;
        }
        self.i - start
    }

    fn number(&mut self) -> Result<&'a str, JsonError> {
        let start = self.i;
        if self.s[self.i] == b'-' {
            self.i += 1;
        }
        let leading_zero = self.s.get(self.i) == Some(&b'0');
        match self.digits() {
            0 => return Err(self.err("invalid number")),
            n if leading_zero && n > 1 => return Err(self.err("invalid number")),
            _ => {}
        }
        if self.s.get(self.i) == Some(&b'.') {
            self.i += 1;
            if self.digits() == 0 {
                return Err(self.err("invalid number"));
            }
        }
        if matches!(self.s.get(self.i), Some(b'e' | b'E')) {
            self.i += 1;
            if matches!(self.s.get(self.i), Some(b'+' | b'-')) {
                self.i += 1;
            }
            if self.digits() == 0 {
                return Err(self.err("invalid number"));
            }
        }
        Ok(&self.text[start..self.i])
    }

    /// A string from its opening quote; borrowed when it holds no escape.
    fn string(&mut self) -> Result<Cow<'a, str>, JsonError> {
        self.i += 1;
        let mut start = self.i;
        let mut owned: Option<String> = None;
        loop {
            match self.s.get(self.i) {
                None => return Err(self.err("EOF while parsing a string")),
                Some(b'"') => {
                    let tail = &self.text[start..self.i];
                    self.i += 1;
                    return Ok(match owned {
                        None => Cow::Borrowed(tail),
                        Some(mut s) => {
                            s.push_str(tail);
                            Cow::Owned(s)
                        }
                    });
                }
                Some(b'\\') => {
                    let s = owned.get_or_insert_with(String::new);
                    s.push_str(&self.text[start..self.i]);
                    self.i += 1;
                    let c = self.escape()?;
                    owned.get_or_insert_with(String::new).push(c);
                    start = self.i;
                }
                Some(0..=0x1f) => {
                    return Err(self.err("control character (\\u0000-\\u001F) found while parsing a string"))
                }
                Some(_) => self.i += 1,
            }
        }
    }

    /// The character of the escape after a backslash.
    fn escape(&mut self) -> Result<char, JsonError> {
        let c = self.s.get(self.i).copied().ok_or_else(|| self.err("EOF while parsing a string"))?;
        self.i += 1;
        Ok(match c {
            b'"' => '"',
            b'\\' => '\\',
            b'/' => '/',
            b'b' => '\u{8}',
            b'f' => '\u{c}',
            b'n' => '\n',
            b'r' => '\r',
            b't' => '\t',
            b'u' => {
                let hi = self.hex4()?;
                let code = match hi {
                    0xd800..=0xdbff => {
                        if !self.s[self.i..].starts_with(b"\\u") {
                            return Err(self.err("lone leading surrogate in hex escape"));
                        }
                        self.i += 2;
                        let lo = self.hex4()?;
                        if !(0xdc00..=0xdfff).contains(&lo) {
                            return Err(self.err("lone leading surrogate in hex escape"));
                        }
                        0x10000 + ((hi - 0xd800) << 10) + (lo - 0xdc00)
                    }
                    0xdc00..=0xdfff => return Err(self.err("lone leading surrogate in hex escape")),
                    _ => hi,
                };
                char::from_u32(code).ok_or_else(|| self.err("invalid unicode code point"))?
            }
            _ => return Err(self.err("invalid escape")),
        })
    }

    fn hex4(&mut self) -> Result<u32, JsonError> {
        let digits = self.s.get(self.i..self.i + 4).ok_or_else(|| self.err("EOF while parsing a string"))?;
        let mut v = 0;
        for &d in digits {
            v = v * 16 + char::from(d).to_digit(16).ok_or_else(|| self.err("invalid escape"))?;
        }
        self.i += 4;
        Ok(v)
    }
}

/// serde's list of what was expected: `` `a` ``, `` `a` or `b` ``, `` one of `a`, `b`, `c` ``.
pub fn one_of(names: &[&str]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
    match quoted.as_slice() {
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        _ => format!("one of {}", quoted.join(", ")),
    }
}

impl<'a> Value<'a> {
    /// serde's words for what this value is (`invalid type: {this}, expected …`).
    fn unexpected(&self) -> String {
        match &self.json {
            Json::Null => "null".into(),
            Json::Bool(b) => format!("boolean `{b}`"),
            Json::Number(n) if n.contains(['.', 'e', 'E']) => format!("floating point `{n}`"),
            Json::Number(n) => format!("integer `{n}`"),
            Json::String(s) => format!("string \"{s}\""),
            Json::Array(_) => "sequence".into(),
            Json::Object(_) => "map".into(),
        }
    }

    /// `invalid type: …, expected {expected}` at this value.
    pub fn invalid_type(&self, expected: &str) -> JsonError {
        JsonError::new(self.at, format!("invalid type: {}, expected {expected}", self.unexpected()))
    }

    /// True for `null`.
    pub fn is_null(&self) -> bool {
        self.json == Json::Null
    }

    /// A number as an `f64` (finite: a literal too large for one is refused).
    pub fn f64(&self) -> Result<f64, JsonError> {
        match self.json {
            Json::Number(n) => match parse_f64(n) {
                Some(v) if v.is_finite() => Ok(v),
                _ => Err(JsonError::new(self.at, "number out of range")),
            },
            _ => Err(self.invalid_type("f64")),
        }
    }

    /// A whole number from 0 to `u64::MAX`.
    pub fn u64(&self) -> Result<u64, JsonError> {
        match self.json {
            Json::Number(n) if !n.contains(['.', 'e', 'E']) => n.parse().map_err(|_| {
                let what = if n.starts_with('-') { "invalid value" } else { "number out of range" };
                JsonError::new(self.at, format!("{what}: integer `{n}`, expected u64"))
            }),
            _ => Err(self.invalid_type("u64")),
        }
    }

    /// A string.
    pub fn str(&self) -> Result<&str, JsonError> {
        match &self.json {
            Json::String(s) => Ok(s),
            _ => Err(self.invalid_type("a string")),
        }
    }

    /// A string or `null` (serde's `Option<String>`).
    pub fn opt_string(&self) -> Result<Option<String>, JsonError> {
        if self.is_null() {
            Ok(None)
        } else {
            self.str().map(|s| Some(s.to_string()))
        }
    }

    /// An array's items.
    pub fn array(&self) -> Result<&[Value<'a>], JsonError> {
        match &self.json {
            Json::Array(items) => Ok(items),
            _ => Err(self.invalid_type("a sequence")),
        }
    }

    /// An array of exactly `N` items (`invalid length n, expected {expected}` otherwise).
    pub fn tuple<const N: usize>(&self, expected: &str) -> Result<&[Value<'a>; N], JsonError> {
        let items = match &self.json {
            Json::Array(items) => items,
            _ => return Err(self.invalid_type(expected)),
        };
        items
            .as_slice()
            .try_into()
            .map_err(|_| JsonError::new(self.at, format!("invalid length {}, expected {expected}", items.len())))
    }

    /// An object's fields by name: `names[i]`'s value (if given) at `i`. A key given twice is
    /// refused (`duplicate field`); a key not in `names` is refused (`unknown field`, listing
    /// `names`) when `deny_unknown`, else skipped. A non-object is refused as `expected`.
    pub fn fields<const N: usize>(
        &self,
        names: &[&'static str; N],
        expected: &str,
        deny_unknown: bool,
    ) -> Result<[Option<&Value<'a>>; N], JsonError> {
        let Json::Object(pairs) = &self.json else { return Err(self.invalid_type(expected)) };
        let mut found = [None; N];
        for (key, value) in pairs {
            match names.iter().position(|n| *n == key) {
                Some(i) if found[i].is_some() => {
                    return Err(JsonError::new(value.at, format!("duplicate field `{}`", names[i])))
                }
                Some(i) => found[i] = Some(value),
                None if deny_unknown => return Err(unknown_field(value.at, key, names)),
                None => {}
            }
        }
        Ok(found)
    }
}

/// `unknown field `key`, expected …` (serde's wording), at byte `at`.
pub fn unknown_field(at: usize, key: &str, names: &[&str]) -> JsonError {
    JsonError::new(at, format!("unknown field `{key}`, expected {}", one_of(names)))
}

/// `missing field `name``, at the end of the object `of`.
pub fn missing_field(of: &Value<'_>, name: &str) -> JsonError {
    JsonError::new(of.at, format!("missing field `{name}`"))
}

/// A field that must be given: its value, or `missing field` at the end of `of`.
pub fn required<'v, 'a>(of: &Value<'a>, value: Option<&'v Value<'a>>, name: &str) -> Result<&'v Value<'a>, JsonError> {
    value.ok_or_else(|| missing_field(of, name))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn err(text: &str) -> String {
        parse(text).expect_err("refused").located(text)
    }

    #[test]
    fn reads_every_kind_of_value() {
        let v = parse(r#" {"a": [1, -2.5e3, true, false, null], "b": "x\"\u00e9\ud83d\ude00\n", "c": {}} "#)
            .expect("parses");
        let [a, b, c] = v.fields(&["a", "b", "c"], "a map", true).expect("fields");
        let a = a.expect("a").array().expect("array");
        assert_eq!(a[0].f64(), Ok(1.0));
        assert_eq!(a[0].u64(), Ok(1));
        assert_eq!(a[1].f64(), Ok(-2500.0));
        assert_eq!((a[2].json.clone(), a[3].json.clone()), (Json::Bool(true), Json::Bool(false)));
        assert!(a[4].is_null());
        assert_eq!(b.expect("b").str(), Ok("x\"é😀\n"));
        assert_eq!(c.expect("c").json, Json::Object(vec![]));
        assert!(matches!(parse(r#""plain""#).expect("s").json, Json::String(Cow::Borrowed("plain"))));
        assert_eq!(parse("18446744073709551615").expect("n").u64(), Ok(u64::MAX));
        assert_eq!(parse("0.1").expect("n").f64(), Ok(0.1));
    }

    #[test]
    fn refuses_what_is_not_json_with_the_place() {
        for (text, says) in [
            ("", "EOF while parsing a value at line 1 column 0"),
            ("[1,", "EOF while parsing a value"),
            ("[1 2]", "expected `,` or `]` at line 1 column 3"),
            ("{\"a\" 1}", "expected `:`"),
            ("{\"a\":1,}", "key must be a string"),
            ("{1:2}", "key must be a string"),
            ("[01]", "invalid number"),
            ("[1.]", "invalid number"),
            ("[-]", "invalid number"),
            ("tru", "expected ident"),
            ("\"a\u{1}\"", "control character"),
            ("\"\\ud800\"", "surrogate"),
            ("\"\\x\"", "invalid escape"),
            ("{} x", "trailing characters"),
            ("{\n\"a\": @}", "expected value at line 2 column 5"),
            ("\"abc", "EOF while parsing a string"),
            ("[1e999]", ""),
        ] {
            if says.is_empty() {
                let v = parse(text).expect("syntax is fine");
                assert!(v.array().expect("array")[0].f64().is_err(), "{text}");
                continue;
            }
            let m = err(text);
            assert!(m.contains(says), "{text}: {m}");
        }
        let deep = "[".repeat(MAX_DEPTH + 1);
        assert!(err(&deep).contains("recursion limit"));
        assert!(parse(&format!("{}{}", "[".repeat(MAX_DEPTH), "]".repeat(MAX_DEPTH))).is_ok());
    }

    #[test]
    fn field_readers_use_serdes_words() {
        let v = parse(r#"{"a": 1, "a": 2}"#).expect("parses");
        assert_eq!(v.fields(&["a"], "x", true).expect_err("dup").message, "duplicate field `a`");
        let v = parse(r#"{"z": 1}"#).expect("parses");
        let e = v.fields(&["a", "b", "c"], "x", true).expect_err("unknown").message;
        assert_eq!(e, "unknown field `z`, expected one of `a`, `b`, `c`");
        assert_eq!(
            v.fields(&["a", "b"], "x", true).expect_err("unknown").message,
            "unknown field `z`, expected `a` or `b`"
        );
        assert_eq!(v.fields(&["a"], "x", false).expect("skipped"), [None]);
        let s = parse(r#"["x", 1.5, -1, [1]]"#).expect("parses");
        let s = s.array().expect("array");
        assert_eq!(s[0].f64().expect_err("string").message, "invalid type: string \"x\", expected f64");
        assert_eq!(s[1].u64().expect_err("float").message, "invalid type: floating point `1.5`, expected u64");
        assert_eq!(s[2].u64().expect_err("negative").message, "invalid value: integer `-1`, expected u64");
        assert_eq!(s[3].tuple::<2>("2 things").expect_err("short").message, "invalid length 1, expected 2 things");
        assert_eq!(
            s[0].fields(&["a"], "struct X", true).expect_err("no map").message,
            "invalid type: string \"x\", expected struct X"
        );
    }
}
