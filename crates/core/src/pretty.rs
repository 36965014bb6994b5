//! Pretty JSON text of any `serde::Serialize` value, byte for byte what
//! `serde_json::to_string_pretty` writes: two-space indents, `"key": value`, `[]` and `{}` when
//! empty, strings escaped as serde_json escapes them, integers in decimal, a finite float in
//! the shortest digits that read back (a whole one with `.0`, an exponent below 1e-5 and from
//! 1e16 on), a NaN or an infinity as `null`.
//!
//! Why not serde_json's serializer: the page writes three documents (the clusters JSON export,
//! session files, Save scene), and serde_json's serializer with its float writer (`zmij`) and
//! the derived code copied for it was 7 kB of the page's gzipped module. This one is plain
//! string pushing, and its floats take their digits from [`crate::numfmt::floatfmt::shortest_parts`]
//! (the standard library's natively, the browser's in the page). The CLI writes the same
//! documents with serde_json: the tests below, and the end-to-end export tests, hold the two
//! to the same bytes.

use serde::ser::{self, Serialize};

/// `serde_json::to_string_pretty(value)`, or `None` where serde_json would fail (a map key
/// that is not a string or an integer, a derive's custom error).
pub fn to_string_pretty<T: Serialize + ?Sized>(value: &T) -> Option<String> {
    let mut out = Pretty { out: String::new(), depth: 0 };
    value.serialize(&mut out).ok()?;
    Some(out.out)
}

/// Why a value could not be written (the message is not kept: no caller shows it).
#[derive(Debug)]
pub struct Unwritable;

impl std::fmt::Display for Unwritable {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("not writable as JSON")
    }
}

impl std::error::Error for Unwritable {}

impl ser::Error for Unwritable {
    fn custom<M: std::fmt::Display>(_: M) -> Self {
        Unwritable
    }
}

/// The writer: the text so far and the nesting depth.
struct Pretty {
    out: String,
    depth: usize,
}

impl Pretty {
    fn newline(&mut self) {
        self.out.push('\n');
        for _ in 0..self.depth {
            self.out.push_str("  ");
        }
    }

    /// Opens `[` or `{`.
    fn open(&mut self, c: char) -> Compound<'_> {
        self.out.push(c);
        self.depth += 1;
        Compound { w: self, first: true }
    }

    /// Closes an array or object with `c`, on its own line unless it is `empty`.
    fn close(&mut self, empty: bool, c: char) {
        self.depth -= 1;
        if !empty {
            self.newline();
        }
        self.out.push(c);
    }

    fn string(&mut self, s: &str) {
        self.out.push('"');
        for c in s.chars() {
            match c {
                '"' => self.out.push_str("\\\""),
                '\\' => self.out.push_str("\\\\"),
                '\n' => self.out.push_str("\\n"),
                '\r' => self.out.push_str("\\r"),
                '\t' => self.out.push_str("\\t"),
                '\u{8}' => self.out.push_str("\\b"),
                '\u{c}' => self.out.push_str("\\f"),
                c if (c as u32) < 0x20 => {
                    const HEX: &[u8; 16] = b"0123456789abcdef";
                    self.out.push_str("\\u00");
                    self.out.push(HEX[(c as usize) >> 4] as char);
                    self.out.push(HEX[(c as usize) & 15] as char);
                }
                c => self.out.push(c),
            }
        }
        self.out.push('"');
    }

    fn float(&mut self, v: f64) {
        if !v.is_finite() {
            self.out.push_str("null");
            return;
        }
        if v.is_sign_negative() {
            self.out.push('-');
        }
        if v == 0.0 {
            self.out.push_str("0.0");
            return;
        }
        // v = 0.d₁d₂… · 10^point, so the first digit's power of ten is point − 1.
        let (digits, point) = crate::numfmt::floatfmt::shortest_parts(v.abs());
        let (n, exp) = (digits.len() as i32, point - 1);
        let digit = |i: i32| (b'0' + digits[i as usize]) as char;
        if (-5..=15).contains(&exp) {
            if exp < 0 {
                self.out.push_str("0.");
                (0..-point).for_each(|_| self.out.push('0'));
                (0..n).for_each(|i| self.out.push(digit(i)));
            } else {
                (0..point).for_each(|i| self.out.push(if i < n { digit(i) } else { '0' }));
                self.out.push('.');
                if n > point {
                    (point..n).for_each(|i| self.out.push(digit(i)));
                } else {
                    self.out.push('0');
                }
            }
        } else {
            self.out.push(digit(0));
            if n > 1 {
                self.out.push('.');
                (1..n).for_each(|i| self.out.push(digit(i)));
            }
            self.out.push_str(if exp < 0 { "e-" } else { "e+" });
            self.out.push_str(&exp.unsigned_abs().to_string());
        }
    }
}

/// An open array or object: whether no element has been written yet.
struct Compound<'a> {
    w: &'a mut Pretty,
    first: bool,
}

impl Compound<'_> {
    /// Starts an element (or a key) on its own line.
    fn next(&mut self) {
        if !self.first {
            self.w.out.push(',');
        }
        self.first = false;
        self.w.newline();
    }

    fn key(&mut self, key: &str) {
        self.next();
        self.w.string(key);
        self.w.out.push_str(": ");
    }

    fn close(self, c: char) {
        self.w.close(self.first, c);
    }
}

type Done = Result<(), Unwritable>;

impl<'a> ser::Serializer for &'a mut Pretty {
    type Ok = ();
    type Error = Unwritable;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Variant<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Variant<'a>;

    fn serialize_bool(self, v: bool) -> Done {
        self.out.push_str(if v { "true" } else { "false" });
        Ok(())
    }
    fn serialize_i8(self, v: i8) -> Done {
        self.serialize_i64(i64::from(v))
    }
    fn serialize_i16(self, v: i16) -> Done {
        self.serialize_i64(i64::from(v))
    }
    fn serialize_i32(self, v: i32) -> Done {
        self.serialize_i64(i64::from(v))
    }
    fn serialize_i64(self, v: i64) -> Done {
        self.out.push_str(&v.to_string());
        Ok(())
    }
    fn serialize_u8(self, v: u8) -> Done {
        self.serialize_u64(u64::from(v))
    }
    fn serialize_u16(self, v: u16) -> Done {
        self.serialize_u64(u64::from(v))
    }
    fn serialize_u32(self, v: u32) -> Done {
        self.serialize_u64(u64::from(v))
    }
    fn serialize_u64(self, v: u64) -> Done {
        self.out.push_str(&v.to_string());
        Ok(())
    }
    fn serialize_f32(self, _: f32) -> Done {
        // serde_json writes an f32's own shortest digits; no document here holds one.
        Err(Unwritable)
    }
    fn serialize_f64(self, v: f64) -> Done {
        self.float(v);
        Ok(())
    }
    fn serialize_char(self, v: char) -> Done {
        self.string(v.encode_utf8(&mut [0; 4]));
        Ok(())
    }
    fn serialize_str(self, v: &str) -> Done {
        self.string(v);
        Ok(())
    }
    fn serialize_bytes(self, v: &[u8]) -> Done {
        v.serialize(self)
    }
    fn serialize_none(self) -> Done {
        self.serialize_unit()
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Done {
        v.serialize(self)
    }
    fn serialize_unit(self) -> Done {
        self.out.push_str("null");
        Ok(())
    }
    fn serialize_unit_struct(self, _: &'static str) -> Done {
        self.serialize_unit()
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, variant: &'static str) -> Done {
        self.string(variant);
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Done {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        v: &T,
    ) -> Done {
        let mut outer = self.open('{');
        outer.key(variant);
        v.serialize(&mut *outer.w)?;
        outer.close('}');
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Compound<'a>, Unwritable> {
        Ok(self.open('['))
    }
    fn serialize_tuple(self, _: usize) -> Result<Compound<'a>, Unwritable> {
        Ok(self.open('['))
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Unwritable> {
        Ok(self.open('['))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Variant<'a>, Unwritable> {
        Ok(Variant::open(self, variant, '['))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Compound<'a>, Unwritable> {
        Ok(self.open('{'))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Compound<'a>, Unwritable> {
        Ok(self.open('{'))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        variant: &'static str,
        _: usize,
    ) -> Result<Variant<'a>, Unwritable> {
        Ok(Variant::open(self, variant, '{'))
    }
}

/// A tuple or struct variant: `{ "Variant": [ … ] }` or `{ "Variant": { … } }`, as serde_json
/// writes them: the outer object, opened with its one key, around the inner array or object.
struct Variant<'a> {
    inner: Compound<'a>,
}

impl<'a> Variant<'a> {
    fn open(w: &'a mut Pretty, variant: &str, c: char) -> Self {
        let mut outer = w.open('{');
        outer.key(variant);
        Variant { inner: outer.w.open(c) }
    }

    fn close(self, c: char) {
        let Compound { w, first } = self.inner;
        w.close(first, c);
        w.close(false, '}');
    }
}

impl ser::SerializeSeq for Compound<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Done {
        self.next();
        v.serialize(&mut *self.w)
    }
    fn end(self) -> Done {
        self.close(']');
        Ok(())
    }
}

impl ser::SerializeTuple for Compound<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Done {
        ser::SerializeSeq::serialize_element(self, v)
    }
    fn end(self) -> Done {
        ser::SerializeSeq::end(self)
    }
}

impl ser::SerializeTupleStruct for Compound<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Done {
        ser::SerializeSeq::serialize_element(self, v)
    }
    fn end(self) -> Done {
        ser::SerializeSeq::end(self)
    }
}

impl ser::SerializeTupleVariant for Variant<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Done {
        ser::SerializeSeq::serialize_element(&mut self.inner, v)
    }
    fn end(self) -> Done {
        self.close(']');
        Ok(())
    }
}

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, key: &T) -> Done {
        let key = key.serialize(KeyText)?;
        self.key(&key);
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Done {
        v.serialize(&mut *self.w)
    }
    fn end(self) -> Done {
        self.close('}');
        Ok(())
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Done {
        self.key(key);
        v.serialize(&mut *self.w)
    }
    fn end(self) -> Done {
        self.close('}');
        Ok(())
    }
}

impl ser::SerializeStructVariant for Variant<'_> {
    type Ok = ();
    type Error = Unwritable;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: &'static str, v: &T) -> Done {
        ser::SerializeStruct::serialize_field(&mut self.inner, key, v)
    }
    fn end(self) -> Done {
        self.close('}');
        Ok(())
    }
}

/// A map key as serde_json takes it: a string as it is, an integer as its digits; anything
/// else is refused, as serde_json refuses it.
struct KeyText;

impl ser::Serializer for KeyText {
    type Ok = String;
    type Error = Unwritable;
    type SerializeSeq = ser::Impossible<String, Unwritable>;
    type SerializeTuple = ser::Impossible<String, Unwritable>;
    type SerializeTupleStruct = ser::Impossible<String, Unwritable>;
    type SerializeTupleVariant = ser::Impossible<String, Unwritable>;
    type SerializeMap = ser::Impossible<String, Unwritable>;
    type SerializeStruct = ser::Impossible<String, Unwritable>;
    type SerializeStructVariant = ser::Impossible<String, Unwritable>;

    fn serialize_str(self, v: &str) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_char(self, v: char) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, v: &'static str) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, v: &T) -> Result<String, Unwritable> {
        v.serialize(self)
    }
    fn serialize_i8(self, v: i8) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_i16(self, v: i16) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_i32(self, v: i32) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_i64(self, v: i64) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_u8(self, v: u8) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_u16(self, v: u16) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_u32(self, v: u32) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_u64(self, v: u64) -> Result<String, Unwritable> {
        Ok(v.to_string())
    }
    fn serialize_bool(self, _: bool) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_f32(self, _: f32) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_f64(self, _: f64) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_bytes(self, _: &[u8]) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_none(self) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_unit(self) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_unit_struct(self, _: &'static str) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<String, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeTupleStruct, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Self::SerializeStruct, Unwritable> {
        Err(Unwritable)
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Unwritable> {
        Err(Unwritable)
    }
}

#[cfg(test)]
mod tests {
    use super::to_string_pretty;
    use serde::Serialize;
    use std::collections::BTreeMap;

    fn same<T: Serialize + ?Sized>(v: &T) {
        assert_eq!(to_string_pretty(v).expect("writable"), serde_json::to_string_pretty(v).expect("serde_json"));
    }

    #[derive(Serialize)]
    enum E {
        Unit,
        New(u8),
        Tuple(i32, &'static str),
        Fields { a: f64, b: Vec<u8> },
    }

    #[derive(Serialize)]
    #[serde(tag = "kind", rename_all = "snake_case")]
    enum Tagged {
        Round { r: f64, label: Option<String> },
    }

    #[derive(Serialize)]
    struct S<'a> {
        name: &'a str,
        empty: Vec<u32>,
        none: Option<u8>,
        nested: Vec<Vec<f64>>,
        unit: (),
        e: Vec<E>,
        t: Tagged,
        map: BTreeMap<u32, bool>,
        smap: BTreeMap<String, (u8, char)>,
        empty_map: BTreeMap<String, u8>,
        tuple: (bool, i64, u64),
    }

    #[test]
    fn documents_are_serde_jsons() {
        let s = S {
            name: "a \"b\" \\ \n\r\t\u{8}\u{c}\u{1}\u{1f}\u{7f} é ☃",
            empty: vec![],
            none: None,
            nested: vec![vec![], vec![1.0, -0.0, 0.5]],
            unit: (),
            e: vec![
                E::Unit,
                E::New(3),
                E::Tuple(-4, "x"),
                E::Fields { a: 1e300, b: vec![1, 2] },
                E::Fields { a: 2.5, b: vec![] },
            ],
            t: Tagged::Round { r: 3.3, label: Some("can".into()) },
            map: [(1, true), (20, false)].into_iter().collect(),
            smap: [("k".to_string(), (7, 'q'))].into_iter().collect(),
            empty_map: BTreeMap::new(),
            tuple: (true, i64::MIN, u64::MAX),
        };
        same(&s);
        same(&Vec::<u8>::new());
        same(&"top");
        same(&f64::NAN);
        same(&[f64::INFINITY, f64::NEG_INFINITY]);
    }

    #[test]
    fn floats_are_serde_jsons_at_the_format_edges() {
        let mut v = vec![0.0, -0.0, 1.0, 10.0, 123.456, 0.1, 0.3, 2.0 / 3.0, f64::MAX, f64::MIN_POSITIVE, 5e-324, -7.0];
        for e in -30..30 {
            for m in [1.0, 1.5, 9.999, 123_456_789.012_345_67] {
                v.push(m * 10f64.powi(e));
                v.push(-m * 10f64.powi(e));
            }
        }
        same(&v);
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::same;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn any_float_is_serde_jsons(bits in any::<u64>(), m in -1e7f64..1e7, e in -12i32..20) {
                same(&[f64::from_bits(bits), m, m * 10f64.powi(e), (m * 100.0).round() / 100.0]);
            }

            #[test]
            fn any_string_is_serde_jsons(s in "\\PC{0,12}", c in any::<char>(), b in any::<u8>()) {
                same(&(s, c.to_string(), char::from(b).to_string()));
            }
        }
    }
}
