//! The nearest name, for "did you mean" help lines and the fixes that put it in.

use crate::diagnostic::Fix;
use crate::span::Span;

/// The candidate closest to `name`, if it is close enough to be a plausible typo.
pub fn nearest<'a>(name: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let limit = (name.chars().count() / 3).max(1);
    candidates
        .into_iter()
        .filter(|c| *c != name)
        .map(|c| (strsim::damerau_levenshtein(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min_by_key(|(d, c)| (*d, c.len()))
        .map(|(_, c)| c)
}

/// `help: did you mean `x`?` when a close candidate exists, with the fix that writes `x` over
/// the name at `at`.
pub fn did_you_mean<'a>(name: &str, at: Span, candidates: impl IntoIterator<Item = &'a str>) -> Option<(String, Fix)> {
    nearest(name, candidates).map(|c| {
        (
            format!("did you mean `{c}`?"),
            Fix { title: format!("replace `{name}` with `{c}`"), edits: vec![(at, c.to_string())] },
        )
    })
}

#[cfg(test)]
mod tests {
    #[test]
    fn finds_typos_and_ignores_strangers() {
        assert_eq!(super::nearest("burried", ["non_buried", "buried"]), Some("buried"));
        assert_eq!(super::nearest("rnage", ["range", "default"]), Some("range"));
        assert_eq!(super::nearest("xyz", ["range", "default"]), None);
    }
}
