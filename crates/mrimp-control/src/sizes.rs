//! Dispatch of a size known only at run time to code generated at a constant size.
//!
//! The controller's loops run over joints (n) and task rows (m), both at most seven on the
//! arms it drives. Called with a constant size, a loop unrolls and loses its bounds checks,
//! which at these sizes cost more than the arithmetic. Every size runs the same source, so the
//! same arithmetic in the same order and the same numbers; size 0 stands for "taken at run
//! time" and serves every other size.

/// `$f::<K>(args)` (or `$s.$f::<K>(args)`) with the constant K = `$k` for 1…7, `::<0>` for
/// any other value.
macro_rules! by_size {
    ($k:expr, $s:ident . $f:ident($($arg:expr),* $(,)?)) => {
        match $k {
            1 => $s.$f::<1>($($arg),*),
            2 => $s.$f::<2>($($arg),*),
            3 => $s.$f::<3>($($arg),*),
            4 => $s.$f::<4>($($arg),*),
            5 => $s.$f::<5>($($arg),*),
            6 => $s.$f::<6>($($arg),*),
            7 => $s.$f::<7>($($arg),*),
            _ => $s.$f::<0>($($arg),*),
        }
    };
    ($k:expr, $f:ident($($arg:expr),* $(,)?)) => {
        match $k {
            1 => $f::<1>($($arg),*),
            2 => $f::<2>($($arg),*),
            3 => $f::<3>($($arg),*),
            4 => $f::<4>($($arg),*),
            5 => $f::<5>($($arg),*),
            6 => $f::<6>($($arg),*),
            7 => $f::<7>($($arg),*),
            _ => $f::<0>($($arg),*),
        }
    };
}

pub(crate) use by_size;

#[cfg(test)]
pub(crate) mod tests {
    /// Uniform numbers in [−1, 1) from Marsaglia's xorshift64 started at `seed` (nonzero): the
    /// unit tests' cheap, reproducible inputs.
    pub(crate) fn uniform(mut seed: u64) -> impl FnMut() -> f64 {
        assert_ne!(seed, 0, "xorshift needs a nonzero seed");
        move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
    }
}
