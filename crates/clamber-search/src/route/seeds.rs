//! The seeds of a Route-MSP run's searches, each mixed from the run's seed (splitmix64), so that every segment
//! attempt and shortening window draws a stream of its own and the run stays a pure function of its seed.

/// A seed per segment attempt, mixed from the run's seed (splitmix64), so attempts draw independent streams.
pub(crate) fn segment_seed(seed: u64, level: usize, attempt: usize) -> u64 {
    splitmix64(
        seed ^ (level as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ (attempt as u64).wrapping_mul(0xD1B5_4A32_D192_ED03),
    )
}

/// splitmix64's output mix: turns nearby inputs into unrelated seeds (Route-MSP's segments, the shortening's
/// windows).
pub(crate) fn splitmix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A seed per window search, mixed from the run's seed (splitmix64), apart from the relay's segment seeds.
pub(crate) fn window_seed(seed: u64, attempt: usize) -> u64 {
    splitmix64(seed ^ 0x5348_4F52_5445_4E21 ^ (attempt as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15))
}
