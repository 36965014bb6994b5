//! Substring search by plain comparison. `str::find` with a `&str` needle brings in core's
//! two-way searcher (some 2 kB of the page's module for three calls); every needle here is a
//! few bytes long and every haystack a line or a file's head, where plain comparison is as quick.

/// The byte offset of the first `needle` in `hay`, as `hay.find(needle)` gives it.
pub fn find(hay: &str, needle: &str) -> Option<usize> {
    find_bytes(hay.as_bytes(), needle.as_bytes())
}

/// The offset of the first `needle` in `hay` (bytes).
pub fn find_bytes(hay: &[u8], needle: &[u8]) -> Option<usize> {
    if needle.len() > hay.len() {
        return None;
    }
    (0..=hay.len() - needle.len()).find(|&i| hay[i..].starts_with(needle))
}

/// `text` split around the first `sep`, as `text.split_once(sep)` does.
pub fn split_once<'a>(text: &'a str, sep: &str) -> Option<(&'a str, &'a str)> {
    let i = find(text, sep)?;
    Some((&text[..i], &text[i + sep.len()..]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edges() {
        assert_eq!(find("", ""), Some(0));
        assert_eq!(find("ab", ""), Some(0));
        assert_eq!(find("", "a"), None);
        assert_eq!(find("aab", "ab"), Some(1));
        assert_eq!(find("ab", "abc"), None);
        assert_eq!(split_once("# key: a: b", ": "), Some(("# key", "a: b")));
        assert_eq!(split_once("é: ü", ": "), Some(("é", "ü")));
    }

    #[cfg(not(target_arch = "wasm32"))]
    mod properties {
        use super::*;
        use proptest::prelude::*;

        proptest! {
            #[test]
            fn as_std_finds(hay in "[ab: é]{0,12}", needle in "[ab: é]{0,3}") {
                prop_assert_eq!(find(&hay, &needle), hay.find(needle.as_str()));
                prop_assert_eq!(split_once(&hay, &needle), hay.split_once(needle.as_str()));
            }
        }
    }
}
