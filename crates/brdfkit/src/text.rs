//! Quoting user input in messages: short, one line, and with no control character reaching the
//! terminal raw.

/// Longest excerpt of user input quoted in a message, in characters.
pub const EXCERPT_CHARS: usize = 60;

/// `s` cut to [`EXCERPT_CHARS`] characters (with "..." when cut) and with every control
/// character (NUL, ESC, newlines, ...) written as an escape such as `\u{1b}`.
pub fn excerpt(s: &str) -> String {
    let mut out = String::new();
    for (n, c) in s.chars().enumerate() {
        if n == EXCERPT_CHARS {
            out.push_str("...");
            break;
        }
        if c.is_control() {
            out.extend(c.escape_default());
        } else {
            out.push(c);
        }
    }
    out
}

/// A number as a message shows it: at most 6 significant digits, in exponent form when very
/// large or small, so that 1e308 prints as `1e308` and not as 309 digits.
pub fn number(v: f64) -> String {
    if !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if a != 0.0 && !(1e-4..1e9).contains(&a) {
        let s = format!("{v:.5e}");
        // Trim the mantissa's trailing zeros: 1.50000e12 -> 1.5e12.
        match s.split_once('e') {
            Some((m, e)) => {
                let m = if m.contains('.') { m.trim_end_matches('0').trim_end_matches('.') } else { m };
                format!("{m}e{e}")
            }
            None => s,
        }
    } else {
        let s = format!("{}", (v * 1e6).round() / 1e6);
        if s.len() > 16 { format!("{v:.6}") } else { s }
    }
}

/// The longest message line [`one_line`] gives, in characters.
pub const MAX_MESSAGE_CHARS: usize = 1000;

/// A message as one line: runs of whitespace (newlines included) become one space, every other
/// control character (NUL, ESC, ...) is escaped, and the line is cut at [`MAX_MESSAGE_CHARS`]
/// with "...". What every front end (the command line, Python's `ValueError`, the explorer's
/// JSON errors) does with a message before showing it.
pub fn one_line(s: &str) -> String {
    let mut out = String::new();
    let mut chars = 0;
    for word in s.split_whitespace() {
        if chars > 0 {
            out.push(' ');
            chars += 1;
        }
        for c in word.chars() {
            if chars >= MAX_MESSAGE_CHARS {
                out.push_str("...");
                return out;
            }
            if c.is_control() {
                out.extend(c.escape_default());
            } else {
                out.push(c);
            }
            chars += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn excerpts_are_short_and_escaped() {
        assert_eq!(excerpt("abc"), "abc");
        assert_eq!(excerpt("a\u{1b}[31mb\0"), "a\\u{1b}[31mb\\u{0}");
        let long = "x".repeat(1000);
        assert_eq!(excerpt(&long).chars().count(), EXCERPT_CHARS + 3);
    }

    #[test]
    fn messages_are_one_short_escaped_line() {
        assert_eq!(one_line("a\n  b\tc"), "a b c");
        assert_eq!(one_line("x\u{1b}[2Jy\0"), "x\\u{1b}[2Jy\\u{0}");
        let long = "word ".repeat(1000);
        let cut = one_line(&long);
        assert!(cut.ends_with("...") && cut.chars().count() == MAX_MESSAGE_CHARS + 3, "{}", cut.len());
        assert_eq!(one_line(""), "");
    }

    #[test]
    fn numbers_are_compact() {
        assert_eq!(number(1e308), "1e308");
        assert_eq!(number(-0.1), "-0.1");
        assert_eq!(number(1.5e-7), "1.5e-7");
        assert_eq!(number(20.0), "20");
        assert_eq!(number(f64::NAN), "NaN");
    }
}
