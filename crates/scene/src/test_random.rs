//! A small deterministic random sequence for the unit tests (a 64-bit linear
//! congruential generator: the same numbers on every run and machine).

/// The generator's state.
pub(crate) struct TestRandom(u64);

impl TestRandom {
    /// A sequence starting from `seed`.
    pub(crate) fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next state.
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0
    }

    /// The next state's high 31 bits (the low bits of an LCG repeat soon).
    pub(crate) fn next_u32(&mut self) -> u32 {
        (self.next_u64() >> 33) as u32
    }

    /// A number in [0, 1) from the next state's high 53 bits.
    pub(crate) fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}
