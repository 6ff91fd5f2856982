//! Byte-level tokenizing of GOCAD lines (hand-written: the format is line-based and
//! whitespace-separated, with double-quoted names in some keyword lines).

/// ASCII whitespace as GOCAD files use it (space, tab, CR, vertical tab, form feed).
#[inline]
pub(crate) fn is_ws(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// Whitespace-separated tokens of a line, as byte slices.
pub(crate) struct Tokens<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Tokens<'a> {
    #[inline]
    pub(crate) fn new(s: &'a [u8]) -> Self {
        Tokens { s, i: 0 }
    }

    /// The rest of the line after the current position, trimmed.
    pub(crate) fn rest(&self) -> &'a [u8] {
        trim(&self.s[self.i.min(self.s.len())..])
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];
    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let s = self.s;
        let mut i = self.i;
        while i < s.len() && is_ws(s[i]) {
            i += 1;
        }
        if i >= s.len() {
            self.i = i;
            return None;
        }
        let start = i;
        while i < s.len() && !is_ws(s[i]) {
            i += 1;
        }
        self.i = i;
        Some(&s[start..i])
    }
}

/// Trim GOCAD whitespace on both sides.
pub(crate) fn trim(s: &[u8]) -> &[u8] {
    let mut a = 0;
    let mut b = s.len();
    while a < b && is_ws(s[a]) {
        a += 1;
    }
    while b > a && is_ws(s[b - 1]) {
        b -= 1;
    }
    &s[a..b]
}

/// Parse an unsigned decimal id. `None` on anything else or on overflow.
#[inline]
pub(crate) fn parse_u64(t: &[u8]) -> Option<u64> {
    let t = t.strip_prefix(b"+").unwrap_or(t);
    if t.is_empty() || t.len() > 19 {
        return None;
    }
    let mut v: u64 = 0;
    for &b in t {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v * 10 + d as u64;
    }
    Some(v)
}

/// Parse a finite float (decimal or exponent notation, also Fortran `D` exponents).
#[inline]
pub(crate) fn parse_f64(t: &[u8]) -> Option<f64> {
    let v: f64 = match lexical_core::parse::<f64>(t) {
        Ok(v) => v,
        Err(_) => {
            // Fortran-style exponents (1.5D+03) from old exporters.
            if t.iter().any(|&b| b == b'd' || b == b'D') {
                let s: Vec<u8> = t
                    .iter()
                    .map(|&b| if b == b'd' || b == b'D' { b'e' } else { b })
                    .collect();
                lexical_core::parse::<f64>(&s).ok()?
            } else {
                return None;
            }
        }
    };
    v.is_finite().then_some(v)
}

/// Text tokens of a keyword line: whitespace-separated, `"..."` quoted tokens kept
/// whole without the quotes (inner spaces, also leading ones, preserved).
pub(crate) fn text_tokens(s: &str) -> Vec<String> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        while i < b.len() && is_ws(b[i]) {
            i += 1;
        }
        if i >= b.len() {
            break;
        }
        if b[i] == b'"' {
            let start = i + 1;
            let mut j = start;
            while j < b.len() && b[j] != b'"' {
                j += 1;
            }
            out.push(s[start..j].to_string());
            i = (j + 1).min(b.len());
        } else {
            let start = i;
            while i < b.len() && !is_ws(b[i]) {
                i += 1;
            }
            out.push(s[start..i].to_string());
        }
    }
    out
}

/// A single text value (rest of a line): quoted -> the inside of the quotes, else the
/// trimmed text.
pub(crate) fn text_value(rest: &str) -> String {
    let t = rest.trim_matches(|c: char| c.is_ascii() && is_ws(c as u8));
    if let Some(inner) = t.strip_prefix('"') {
        match inner.find('"') {
            Some(j) => inner[..j].to_string(),
            None => inner.to_string(),
        }
    } else {
        t.to_string()
    }
}

/// Quote a token for writing when it is empty or has whitespace or quotes at risk.
///
/// A token holding a double quote is written as it is (it cannot be quoted; the writer
/// checks that it needs no quotes).
pub(crate) fn quote_token(s: &str) -> String {
    if s.contains('"') {
        s.to_string()
    } else if s.is_empty() || s.bytes().any(is_ws) || s.starts_with('"') {
        format!("\"{s}\"")
    } else {
        s.to_string()
    }
}

/// Quote a whole-line value for writing: always when it contains whitespace (names
/// like `"SKUA Local"`, as GOCAD itself writes them), and whenever reading it back as
/// a rest-of-line would not give it back (empty, leading quote).
/// A value holding a double quote is written as it is (see [`quote_token`]).
pub(crate) fn quote_value(s: &str) -> String {
    if s.contains('"') {
        s.to_string()
    } else if s.is_empty() || s.bytes().any(is_ws) || s.starts_with('"') {
        format!("\"{s}\"")
    } else {
        s.to_string()
    }
}

/// A rest-of-line value with several words (`STRATIGRAPHIC_POSITION name age`):
/// quoted only when reading it back would not give it back.
pub(crate) fn quote_rest(s: &str) -> String {
    let trimmed = s.trim_matches(|c: char| c.is_ascii() && is_ws(c as u8));
    if s.contains('"') {
        s.to_string()
    } else if s.is_empty() || trimmed.len() != s.len() || s.starts_with('"') {
        format!("\"{s}\"")
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_split_on_tabs_spaces_cr() {
        let t: Vec<&[u8]> = Tokens::new(b"  VRTX\t 1  2.5 \r").collect();
        assert_eq!(t, vec![&b"VRTX"[..], b"1", b"2.5"]);
    }

    #[test]
    fn text_tokens_quotes_keep_inner_spaces() {
        assert_eq!(
            text_tokens(r#"" default property"  def-prop"#),
            vec![" default property".to_string(), "def-prop".into()]
        );
        assert_eq!(text_value(r#"" Pdgm_Epic Local" "#), " Pdgm_Epic Local");
        assert_eq!(text_value("SKUA Local "), "SKUA Local");
    }

    #[test]
    fn parse_numbers() {
        assert_eq!(parse_u64(b"0012"), Some(12));
        assert_eq!(parse_u64(b"-1"), None);
        assert_eq!(parse_u64(b"99999999999999999999"), None);
        assert_eq!(parse_f64(b"1.5E+03"), Some(1500.0));
        assert_eq!(parse_f64(b"1.5D+03"), Some(1500.0));
        assert_eq!(parse_f64(b"-2"), Some(-2.0));
        assert_eq!(parse_f64(b"nan"), None);
        assert_eq!(parse_f64(b"CNXYZ"), None);
    }
}
