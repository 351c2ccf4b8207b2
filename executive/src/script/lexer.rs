//! Splits a script into tokens with their byte offsets.

use super::ScriptSyntaxError;

#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Tok {
    Int(i64),
    Real(f64),
    Str(String),
    Bool(bool),
    Name(String),
    Op(&'static str),
    LParen,
    RParen,
    Semi,
    End,
}

#[derive(Debug, Clone)]
pub(crate) struct Token {
    pub tok: Tok,
    pub offset: usize,
}

/// Longest operators first, so `:=` wins over `:`.
const OPERATORS: [&str; 27] = [
    ":=", "+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||", "..", "=", "+", "-", "*",
    "/", "<", ">", "!", "&", "|", "^", "~", "?", ":", "@",
];

pub(crate) fn tokenize(src: &str) -> Result<Vec<Token>, ScriptSyntaxError> {
    let bytes = src.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let c = bytes[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        let start = i;
        let tok = match c {
            b'(' => {
                i += 1;
                Tok::LParen
            }
            b')' => {
                i += 1;
                Tok::RParen
            }
            b';' => {
                i += 1;
                Tok::Semi
            }
            b'\'' | b'"' => {
                let (s, next) = string_literal(src, i)?;
                i = next;
                Tok::Str(s)
            }
            b'0'..=b'9' => {
                let (t, next) = number(src, i)?;
                i = next;
                t
            }
            c if c.is_ascii_alphabetic() || c == b'_' || c == b'@' && next_is_name(bytes, i) => {
                let (t, next) = word(src, i);
                i = next;
                t
            }
            _ => {
                let rest = &src[i..];
                let Some(op) = OPERATORS.iter().find(|op| rest.starts_with(**op)) else {
                    return Err(ScriptSyntaxError {
                        offset: i,
                        message: format!(
                            "unexpected character `{}`",
                            rest.chars().next().unwrap_or(' ')
                        ),
                    });
                };
                // `..` directly followed by a digit is still concatenation; `1.5` was lexed as a number.
                i += op.len();
                Tok::Op(op)
            }
        };
        out.push(Token { tok, offset: start });
    }
    out.push(Token {
        tok: Tok::End,
        offset: src.len(),
    });
    Ok(out)
}

/// A name or `true`/`false`; `@` may start a root key.
fn word(src: &str, start: usize) -> (Tok, usize) {
    let bytes = src.as_bytes();
    let mut j = start + 1;
    while j < bytes.len() && (bytes[j].is_ascii_alphanumeric() || bytes[j] == b'_') {
        j += 1;
    }
    let tok = match &src[start..j] {
        "true" => Tok::Bool(true),
        "false" => Tok::Bool(false),
        w => Tok::Name(w.to_string()),
    };
    (tok, j)
}

fn next_is_name(bytes: &[u8], i: usize) -> bool {
    bytes
        .get(i + 1)
        .is_some_and(|b| b.is_ascii_alphabetic() || *b == b'_')
}

fn string_literal(src: &str, start: usize) -> Result<(String, usize), ScriptSyntaxError> {
    let quote = src.as_bytes()[start];
    match src[start + 1..].bytes().position(|b| b == quote) {
        Some(len) => Ok((src[start + 1..start + 1 + len].to_string(), start + len + 2)),
        None => Err(ScriptSyntaxError {
            offset: start,
            message: "string literal is not closed".to_string(),
        }),
    }
}

fn number(src: &str, start: usize) -> Result<(Tok, usize), ScriptSyntaxError> {
    let bytes = src.as_bytes();
    if src[start..].starts_with("0x") || src[start..].starts_with("0X") {
        let mut j = start + 2;
        while j < bytes.len() && bytes[j].is_ascii_hexdigit() {
            j += 1;
        }
        return i64::from_str_radix(&src[start + 2..j], 16)
            .map(|v| (Tok::Int(v), j))
            .map_err(|_| ScriptSyntaxError {
                offset: start,
                message: format!("`{}` is not a hexadecimal number", &src[start..j]),
            });
    }
    let mut j = start;
    let mut real = false;
    while j < bytes.len() {
        let b = bytes[j];
        let dot_then_digit = b == b'.' && bytes.get(j + 1).is_some_and(u8::is_ascii_digit) && !real;
        let exponent = (b == b'e' || b == b'E') && j > start;
        if b.is_ascii_digit() || dot_then_digit {
            real |= b == b'.';
            j += 1;
        } else if exponent {
            real = true;
            j += 1;
            if j < bytes.len() && (bytes[j] == b'+' || bytes[j] == b'-') {
                j += 1;
            }
        } else {
            break;
        }
    }
    let text = &src[start..j];
    let bad = || ScriptSyntaxError {
        offset: start,
        message: format!("`{text}` is not a number"),
    };
    if real {
        text.parse::<f64>()
            .map(|v| (Tok::Real(v), j))
            .map_err(|_| bad())
    } else {
        text.parse::<i64>()
            .map(|v| (Tok::Int(v), j))
            .map_err(|_| bad())
    }
}
