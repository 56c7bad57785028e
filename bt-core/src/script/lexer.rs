//! The script's tokens, each with its byte offset in the code.

use super::ScriptError;

/// One token.
#[derive(Debug, Clone, PartialEq)]
pub(super) enum Token {
    Int(i64),
    Real(f64),
    Str(String),
    Name(String),
    /// An operator or punctuation: `:=`, `+=`, `..`, `(`, `;`, ...
    Op(&'static str),
    End,
}

/// Longest first, so that `:=` wins over `:` and `..` over a lone `.`.
const OPS: [&str; 29] = [
    ":=", "+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||", "..", "=", "?", ":", "<",
    ">", "|", "^", "&", "+", "-", "*", "/", "!", "~", "(", ")", ";",
];

/// The tokens of `code`, ending with [`Token::End`].
pub(super) fn tokens(code: &str) -> Result<Vec<(Token, usize)>, ScriptError> {
    let bytes = code.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
        } else if c.is_ascii_digit() {
            let (token, end) = number(code, i)?;
            out.push((token, i));
            i = end;
        } else if c == b'\'' || c == b'"' {
            let Some(len) = code[i + 1..].find(c as char) else {
                return Err(ScriptError::at(code, i, "the string is not closed"));
            };
            out.push((Token::Str(code[i + 1..i + 1 + len].to_string()), i));
            i += len + 2;
        } else if c.is_ascii_alphabetic() || c == b'_' || c == b'@' {
            let start = i;
            i += 1;
            while i < bytes.len() && (bytes[i].is_ascii_alphanumeric() || bytes[i] == b'_') {
                i += 1;
            }
            let word = &code[start..i];
            let token = match word {
                "true" => Token::Int(1),
                "false" => Token::Int(0),
                _ => Token::Name(word.to_string()),
            };
            out.push((token, start));
        } else if let Some(op) = OPS.iter().find(|op| code[i..].starts_with(**op)) {
            out.push((Token::Op(op), i));
            i += op.len();
        } else {
            let ch = code[i..].chars().next().unwrap_or('?');
            return Err(ScriptError::at(
                code,
                i,
                format!("unexpected character {ch:?}"),
            ));
        }
    }
    out.push((Token::End, code.len()));
    Ok(out)
}

/// A number at `start`: decimal or `0x` hexadecimal integers, reals with a fraction and/or
/// an exponent (`1.5`, `1e3`, `2.5E-2`; a real needs a digit before the point).
fn number(code: &str, start: usize) -> Result<(Token, usize), ScriptError> {
    let b = code.as_bytes();
    let digits = |mut i: usize, hex: bool| {
        while i < b.len() && (b[i].is_ascii_digit() || (hex && b[i].is_ascii_hexdigit())) {
            i += 1;
        }
        i
    };
    if b[start] == b'0' && matches!(b.get(start + 1), Some(b'x' | b'X')) {
        let end = digits(start + 2, true);
        return i64::from_str_radix(&code[start + 2..end], 16)
            .map(|v| (Token::Int(v), end))
            .map_err(|_| ScriptError::at(code, start, "not a hexadecimal integer in range"));
    }
    let mut end = digits(start, false);
    let mut real = false;
    if b.get(end) == Some(&b'.') && b.get(end + 1).is_some_and(u8::is_ascii_digit) {
        end = digits(end + 1, false);
        real = true;
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(end + 1), Some(b'+' | b'-')));
        if b.get(end + 1 + sign).is_some_and(u8::is_ascii_digit) {
            end = digits(end + 1 + sign, false);
            real = true;
        }
    }
    let text = &code[start..end];
    let token = if real {
        text.parse().map(Token::Real).ok()
    } else {
        text.parse().map(Token::Int).ok()
    };
    token
        .map(|t| (t, end))
        .ok_or_else(|| ScriptError::at(code, start, format!("the number {text} is out of range")))
}
