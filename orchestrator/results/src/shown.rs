//! Text from a user's files echoed in an error, cut short: a value of
//! megabytes would otherwise be echoed whole, once per place that names it.

/// Most characters of one echoed value, or of one line of a message.
pub const MAX_SHOWN: usize = 300;

/// `text`, or its first [`MAX_SHOWN`] characters and how long it was.
pub fn cut(text: &str) -> String {
    match text.char_indices().nth(MAX_SHOWN) {
        None => text.to_owned(),
        Some((at, _)) => format!("{}… ({} bytes in all)", &text[..at], text.len()),
    }
}

/// Every line of a message cut: a TOML parse error quotes the bad line
/// (and a caret line as long), its line and column in its first line.
pub fn cut_lines(text: &str) -> String {
    text.lines().map(cut).collect::<Vec<_>>().join("\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_text_is_cut_and_says_how_long_it_was() {
        assert_eq!(cut("robots"), "robots");
        let long = "é".repeat(MAX_SHOWN + 1);
        let shown = cut(&long);
        assert!(
            shown.starts_with(&"é".repeat(MAX_SHOWN))
                && shown.ends_with(&format!("… ({} bytes in all)", long.len())),
            "{shown}"
        );
        let message = format!("at line 3\n{}\n  ^", "x".repeat(50_000));
        let shown = cut_lines(&message);
        assert!(shown.len() < 2 * MAX_SHOWN, "{}", shown.len());
        assert!(
            shown.starts_with("at line 3\n") && shown.ends_with("\n  ^"),
            "{shown}"
        );
    }
}
