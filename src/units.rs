//! Sizes in words for messages, one way everywhere: "812 bytes", "16 MiB", "1.5 GiB".

const KIB: f64 = 1024.0;

/// `bytes` in binary units with at most one decimal ("15.5 GiB"; a whole value without one:
/// "16 MiB"), plain bytes below 1 KiB.
pub(crate) fn size_text(bytes: u64) -> String {
    const UNITS: [&str; 4] = ["KiB", "MiB", "GiB", "TiB"];
    if bytes < 1024 {
        return format!("{bytes} bytes");
    }
    let mut value = bytes as f64 / KIB;
    let mut unit = 0;
    // Move up a unit before rounding would print 1024.0 of this one.
    while value >= KIB - 0.05 && unit + 1 < UNITS.len() {
        value /= KIB;
        unit += 1;
    }
    let text = format!("{value:.1}");
    format!("{} {}", text.trim_end_matches(".0"), UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::size_text;

    const MIB: u64 = 1 << 20;
    const GIB: u64 = 1 << 30;

    #[test]
    fn sizes_read_as_words() {
        assert_eq!(size_text(0), "0 bytes");
        assert_eq!(size_text(812), "812 bytes");
        assert_eq!(size_text(1024), "1 KiB");
        assert_eq!(size_text(16 * MIB), "16 MiB");
        assert_eq!(size_text(3 * MIB / 2), "1.5 MiB");
        assert_eq!(size_text(2 * GIB), "2 GiB");
        assert_eq!(size_text(GIB + GIB / 2), "1.5 GiB");
        assert_eq!(size_text(31 * GIB / 2), "15.5 GiB");
        // Just under 1 GiB rounds up to it instead of printing "1024 MiB".
        assert_eq!(size_text(GIB - 1), "1 GiB");
        assert_eq!(size_text(u64::MAX), "16777216 TiB");
    }
}
