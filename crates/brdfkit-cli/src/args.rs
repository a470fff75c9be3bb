//! Value parsers that every subcommand's numeric options share, so that `--samples 1e6` means a
//! million, and `--width -5` or `--width 0` gets the option's range in one line rather than
//! clap's "unexpected argument '-5'".
//!
//! A whole-number option is declared as
//! `#[arg(long, default_value_t = 64, value_parser = args::whole(1, 1 << 20), allow_negative_numbers = true)]`;
//! clap then reports `invalid value '-5' for '--spp <SPP>': must be a whole number in [1, 1048576]`.

/// The largest whole number accepted where the range has no upper bound (2^53, the largest
/// integer a written real number such as `1e15` still gives exactly).
pub const UNBOUNDED: u64 = 1 << 53;

/// A whole number in [lo, hi], written as digits (`2000000`, `2_000_000`) or as an exact real
/// number (`2e6`, `1.5e3`).
pub fn parse_whole(s: &str, lo: u64, hi: u64) -> Result<u64, String> {
    let range = if hi >= UNBOUNDED { format!("at least {lo}") } else { format!("in [{lo}, {hi}]") };
    let t = s.trim().replace('_', "");
    let value: Option<f64> = if t.bytes().all(|b| b.is_ascii_digit()) && !t.is_empty() {
        // Digits only: exact, however long (anything past 2^53 is out of range anyway).
        Some(t.parse::<u64>().map(|v| v as f64).unwrap_or(f64::INFINITY))
    } else {
        t.parse::<f64>().ok()
    };
    match value {
        Some(v) if v.is_finite() && v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64 => Ok(v as u64),
        Some(v) if v.is_finite() && v.fract() != 0.0 => Err(format!("must be a whole number {range}, not a fraction")),
        Some(_) => Err(format!("must be a whole number {range}")),
        None => Err(format!("must be a whole number {range} (digits, or a form such as 1e6)")),
    }
}

/// A clap value parser for a `usize` option in [lo, hi].
pub fn whole(lo: usize, hi: usize) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |s| parse_whole(s, lo as u64, hi as u64).map(|v| v as usize)
}

/// A clap value parser for a `u64` option in [lo, hi] (seeds: [0, u64::MAX] parses digits
/// exactly).
pub fn whole_u64(lo: u64, hi: u64) -> impl Fn(&str) -> Result<u64, String> + Clone + Send + Sync + 'static {
    move |s| {
        let t = s.trim().replace('_', "");
        if !t.is_empty()
            && t.bytes().all(|b| b.is_ascii_digit())
            && let Ok(v) = t.parse::<u64>()
            && (lo..=hi).contains(&v)
        {
            return Ok(v);
        }
        parse_whole(s, lo, hi.min(UNBOUNDED))
    }
}

/// A clap value parser for a finite real option in [lo, hi].
pub fn real(lo: f64, hi: f64) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |s| match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v >= lo && v <= hi => Ok(v),
        _ => Err(format!("must be a number in [{lo}, {hi}]")),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn whole_numbers_in_every_spelling() {
        assert_eq!(parse_whole("2000000", 1, UNBOUNDED), Ok(2_000_000));
        assert_eq!(parse_whole("2_000_000", 1, UNBOUNDED), Ok(2_000_000));
        assert_eq!(parse_whole("2e6", 1, UNBOUNDED), Ok(2_000_000));
        assert_eq!(parse_whole("1.5e3", 1, UNBOUNDED), Ok(1500));
        assert_eq!(parse_whole(" 7 ", 1, 10), Ok(7));
        assert!(parse_whole("-5", 1, 10).unwrap_err().contains("in [1, 10]"));
        assert!(parse_whole("0", 1, 10).unwrap_err().contains("in [1, 10]"));
        assert!(parse_whole("11", 1, 10).unwrap_err().contains("in [1, 10]"));
        assert!(parse_whole("2.5", 1, 10).unwrap_err().contains("fraction"));
        assert!(parse_whole("nan", 1, 10).is_err());
        assert!(parse_whole("inf", 1, 10).is_err());
        assert!(parse_whole("1e400", 1, UNBOUNDED).is_err());
        assert!(parse_whole("99999999999999999999999", 1, UNBOUNDED).is_err());
        assert!(parse_whole("ten", 1, 10).unwrap_err().contains("1e6"));
        assert!(parse_whole("", 1, 10).is_err());
    }

    #[test]
    fn seeds_take_the_whole_u64_range() {
        let p = whole_u64(0, u64::MAX);
        assert_eq!(p("18446744073709551615"), Ok(u64::MAX));
        assert_eq!(p("1e3"), Ok(1000));
        assert!(p("-1").is_err());
    }

    #[test]
    fn reals_are_finite_and_in_range() {
        let p = real(-64.0, 64.0);
        assert_eq!(p("-3"), Ok(-3.0));
        assert_eq!(p("1e1"), Ok(10.0));
        assert!(p("65").unwrap_err().contains("[-64, 64]"));
        assert!(p("nan").is_err());
    }
}
