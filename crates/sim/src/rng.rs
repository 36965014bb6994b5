//! A small deterministic random number generator (SplitMix64), so a seed always gives the same
//! simulated rig, on every platform (the generator itself needs no dependency; its normal
//! numbers take their logarithm from the `libm` crate, the same code natively and in wasm).

/// SplitMix64: a 64-bit state advanced by a constant and mixed; fast, tiny, and good enough for
/// sensor noise (it passes BigCrush). Not for anything secret.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng {
    state: u64,
}

impl Rng {
    /// A generator started from `seed` (any value, 0 included).
    pub fn new(seed: u64) -> Self {
        Rng { state: seed }
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A uniform number in `[0, 1)` with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal number (mean 0, σ 1), by the Box–Muller transform.
    pub fn normal(&mut self) -> f64 {
        // 1 − u is in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        // (The logarithm from the `libm` crate and the cosine in degrees: the same bits in the
        // page and the CLI, whose platforms' own maths libraries differ in the last bit.)
        (-2.0 * libm::log(u1)).sqrt() * sonarmap_core::geometry::sin_cos_deg(360.0 * u2).1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_numbers() {
        let (mut a, mut b) = (Rng::new(1), Rng::new(1));
        for _ in 0..100 {
            assert_eq!(a.next_u64(), b.next_u64());
        }
        assert_ne!(Rng::new(1).next_u64(), Rng::new(2).next_u64());
    }

    /// The noise is the same natively and in the browser (run there by `cargo test -p
    /// sonarmap-sim --target wasm32-unknown-unknown --lib`), so a seed gives the same log: these
    /// normal numbers' bits, and a digest of many more.
    #[test]
    #[cfg_attr(target_arch = "wasm32", wasm_bindgen_test::wasm_bindgen_test)]
    fn the_noise_has_the_same_bits_everywhere() {
        let mut r = Rng::new(42);
        let first: Vec<u64> = (0..4).map(|_| r.normal().to_bits()).collect();
        assert_eq!(
            first,
            [0x3fec_3b62_0ee5_015b, 0xbfdc_dab9_6fe7_9015, 0x3fc8_1bf0_69d2_5a47, 0x3fcc_1b68_0ea2_bc6c],
            "{first:x?}"
        );
        let mut digest = 0xcbf2_9ce4_8422_2325u64; // FNV-1a
        for _ in 0..50_000 {
            digest = (digest ^ r.normal().to_bits()).wrapping_mul(0x0000_0100_0000_01b3);
        }
        assert_eq!(digest, 0x533f_2bff_262e_a85f, "digest {digest:#x}");
    }

    #[test]
    fn uniform_and_normal_have_the_right_shape() {
        let mut r = Rng::new(7);
        let n = 20_000;
        let u: Vec<f64> = (0..n).map(|_| r.uniform()).collect();
        assert!(u.iter().all(|v| (0.0..1.0).contains(v)));
        let mean = u.iter().sum::<f64>() / n as f64;
        assert!((mean - 0.5).abs() < 0.01, "uniform mean {mean}");
        let g: Vec<f64> = (0..n).map(|_| r.normal()).collect();
        let m = g.iter().sum::<f64>() / n as f64;
        let var = g.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n as f64;
        assert!(m.abs() < 0.03 && (var - 1.0).abs() < 0.05, "normal mean {m}, variance {var}");
    }
}
