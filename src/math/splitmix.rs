use crate::Real;

/// SplitMix64: a tiny seeded generator for scripted scenes (scene layouts, noise seeds, the
/// scripted ball), so that the library itself does not depend on `rand`. Deterministic on every
/// platform; not for statistics that need a high-quality generator.
#[derive(Clone, Copy, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> Real {
        (self.next_u64() >> 11) as Real / (1u64 << 53) as Real
    }

    /// Uniform in [r\[0\], r\[1\]).
    pub fn range(&mut self, r: [Real; 2]) -> Real {
        r[0] + (r[1] - r[0]) * self.uniform()
    }
}
