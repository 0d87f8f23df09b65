//! Glob patterns over result-column names (`--output-variables`, FMPy's `output=`).
//!
//! `*` matches any run of characters (also none, also `.`), `?` exactly one character, `\`
//! makes the next character literal (`\*`, `\?`, `\\`). Every other character is itself; in
//! particular `[` and `]` are literal, unlike in shell globs, because FMI array elements are
//! named `x[1]`: the pattern `x[1]` means the variable `x[1]`, and `x[*]` every element of `x`.
//! A pattern without an unescaped `*` or `?` is a plain name.

/// Whether `text` has an unescaped `*` or `?`.
pub fn is_pattern(text: &str) -> bool {
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        match c {
            '\\' => {
                chars.next();
            }
            '*' | '?' => return true,
            _ => {}
        }
    }
    false
}

/// The name a pattern without wildcards stands for (its escapes removed).
pub fn unescape(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut chars = text.chars();
    while let Some(c) = chars.next() {
        if c == '\\' {
            if let Some(next) = chars.next() {
                out.push(next);
            } else {
                out.push('\\');
            }
        } else {
            out.push(c);
        }
    }
    out
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Token {
    Literal(char),
    One,
    Any,
}

fn tokens(pattern: &str) -> Vec<Token> {
    let mut out = Vec::with_capacity(pattern.len());
    let mut chars = pattern.chars();
    while let Some(c) = chars.next() {
        out.push(match c {
            '\\' => Token::Literal(chars.next().unwrap_or('\\')),
            '*' => Token::Any,
            '?' => Token::One,
            c => Token::Literal(c),
        });
    }
    out
}

/// Whether `name` matches `pattern` as a whole. Linear in `pattern.len() * name.len()` at worst
/// (the usual backtracking over the last `*`), never exponential.
pub fn matches(pattern: &str, name: &str) -> bool {
    let pattern = tokens(pattern);
    let name: Vec<char> = name.chars().collect();
    let (mut p, mut n) = (0, 0);
    // The last `*` seen and the name position it was tried at.
    let mut star: Option<(usize, usize)> = None;
    while n < name.len() {
        match pattern.get(p) {
            Some(Token::Any) => {
                star = Some((p, n));
                p += 1;
            }
            Some(Token::One) => {
                p += 1;
                n += 1;
            }
            Some(Token::Literal(c)) if *c == name[n] => {
                p += 1;
                n += 1;
            }
            _ => match star {
                Some((sp, sn)) => {
                    p = sp + 1;
                    n = sn + 1;
                    star = Some((sp, sn + 1));
                }
                None => return false,
            },
        }
    }
    pattern[p..].iter().all(|t| *t == Token::Any)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brackets_are_literal_and_stars_match_any_run() {
        assert!(matches("x[1]", "x[1]"));
        assert!(!matches("x[1]", "x1"));
        assert!(matches("x[*]", "x[1]"));
        assert!(matches("x[*]", "x[12]"));
        assert!(!matches("x[*]", "xx[1]"));
        assert!(matches("plant.x[?]", "plant.x[9]"));
        assert!(!matches("plant.x[?]", "plant.x[10]"));
        assert!(matches("*", ""));
        assert!(matches("*.u*", "controller.u1"));
        assert!(!matches("*.u*", "controller.sigma_h"));
        assert!(matches("a*b*c", "aXbYbZc"));
        assert!(!matches("a*b*c", "aXbYbZ"));
        assert!(matches(r"a\*", "a*"));
        assert!(!matches(r"a\*", "ab"));
        assert!(matches(r"a\?", "a?"));
        assert!(matches(r"back\\slash", r"back\slash"));
    }

    #[test]
    fn a_pattern_is_text_with_an_unescaped_wildcard() {
        assert!(is_pattern("x[*]"));
        assert!(is_pattern("u?"));
        assert!(!is_pattern("x[1]"));
        assert!(!is_pattern(r"a\*b"));
        assert_eq!(unescape(r"a\*b"), "a*b");
        assert_eq!(unescape("x[1]"), "x[1]");
    }

    #[test]
    fn many_stars_do_not_explode() {
        let name = "a".repeat(2000);
        let pattern = format!("{}b", "*a".repeat(200));
        assert!(!matches(&pattern, &name));
    }
}
