//! A reader of fuzz input: parameters from the first bytes, then the payload.
//!
//! Why not the `arbitrary` crate: the library would need it as a dependency for the replay test,
//! and its encoding is not guaranteed stable between versions, so saved inputs could silently
//! change meaning. This reader is a dozen lines, and past the end of the data it reads zeros,
//! so every input, even an empty one, means something.

/// Bytes read front to back; reads past the end give zeros.
#[derive(Clone, Debug)]
pub struct Input<'a> {
    data: &'a [u8],
}

impl<'a> Input<'a> {
    /// A reader over `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Input { data }
    }

    /// The next byte (0 past the end).
    pub fn byte(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    /// The next 2 bytes, little-endian.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.byte(), self.byte()])
    }

    /// The next 8 bytes, little-endian.
    pub fn u64(&mut self) -> u64 {
        let mut b = [0u8; 8];
        for slot in &mut b {
            *slot = self.byte();
        }
        u64::from_le_bytes(b)
    }

    /// A number meant to hit edge cases often: one byte picks the kind — a special value (NaN,
    /// ±∞, ±0, the extremes), a small multiple of ½ (so exact ties and thresholds are common),
    /// or any `f64` bit pattern.
    pub fn number(&mut self) -> f64 {
        const SPECIAL: [f64; 12] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            1e300,
            -1e300,
            1e-300,
            f64::EPSILON,
        ];
        match self.byte() % 4 {
            0 => SPECIAL[usize::from(self.byte()) % SPECIAL.len()],
            1 | 2 => f64::from(self.byte() as i8) * 0.5,
            _ => f64::from_bits(self.u64()),
        }
    }

    /// True when no byte is left.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    /// Everything not read yet.
    pub fn rest(self) -> &'a [u8] {
        self.data
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_zeros_past_the_end() {
        let mut i = Input::new(&[1, 2, 3]);
        assert_eq!(i.byte(), 1);
        assert_eq!(i.u16(), 0x0302);
        assert!(i.is_empty());
        assert_eq!((i.byte(), i.u64()), (0, 0));
        assert!(Input::new(&[0, 0]).number().is_nan());
        assert_eq!(Input::new(&[1, 0xfe]).number(), -1.0);
    }
}
