//! A small well-formedness scan that finds the line of an XML error, for messages where the
//! URDF parser reports none (urdf-rs's XML builder gives no position for mis-nested tags).
//!
//! It checks tag nesting, quotes, comments, CDATA and processing instructions; it is not a
//! validating parser (entities and names are not checked).

/// The first well-formedness error in `xml`: its 1-based line and a description.
pub fn first_error(xml: &str) -> Option<(usize, String)> {
    scan(xml, |_| {})
}

/// An element that is a child of the root element (`<link>`, `<joint>` in a URDF).
pub struct TopElement<'a> {
    /// Tag name.
    pub tag: &'a str,
    /// Its `name` attribute, when it has one.
    pub name: Option<&'a str>,
    /// 1-based line of its start tag.
    pub line: usize,
    /// Its text, start tag to end tag.
    pub text: &'a str,
}

/// The children of the root element, in order (of a well-formed document; scanning stops at
/// the first error).
pub fn top_elements(xml: &str) -> Vec<TopElement<'_>> {
    let mut out = Vec::new();
    let mut open: Option<(usize, &str, Option<&str>, usize)> = None;
    scan(xml, |t: Tag<'_>| {
        if t.depth == 1 && !t.closing {
            let name = attribute(t.body, "name");
            if t.self_closing {
                out.push(TopElement {
                    tag: t.name,
                    name,
                    line: t.line,
                    text: &xml[t.start..t.end],
                });
            } else {
                open = Some((t.start, t.name, name, t.line));
            }
        } else if t.depth == 1 && t.closing {
            if let Some((start, tag, name, line)) = open.take() {
                out.push(TopElement {
                    tag,
                    name,
                    line,
                    text: &xml[start..t.end],
                });
            }
        }
    });
    out
}

/// The value of attribute `key` in a start tag's body (`link name="a"` → `a`).
fn attribute<'a>(body: &'a str, key: &str) -> Option<&'a str> {
    let mut rest = body;
    while let Some(p) = rest.find(key) {
        let before = rest[..p].chars().last();
        let after = rest[p + key.len()..].trim_start();
        rest = &rest[p + key.len()..];
        if before.is_some_and(|c| !c.is_whitespace()) {
            continue;
        }
        if let Some(v) = after.strip_prefix('=') {
            let v = v.trim_start();
            let q = v.chars().next()?;
            if q == '"' || q == '\'' {
                return v[1..].find(q).map(|e| &v[1..1 + e]);
            }
        }
    }
    None
}

/// A tag as the scan meets it.
struct Tag<'a> {
    name: &'a str,
    /// Between `<` and `>`.
    body: &'a str,
    /// Byte range of the whole tag.
    start: usize,
    end: usize,
    line: usize,
    closing: bool,
    self_closing: bool,
    /// Nesting depth of the element (the root is 0), for start and end tags alike.
    depth: usize,
}

/// Scans `xml`, calling `on_tag` for every start, end and empty tag; returns the first error.
fn scan<'a>(xml: &'a str, mut on_tag: impl FnMut(Tag<'a>)) -> Option<(usize, String)> {
    let b = xml.as_bytes();
    let line_at = |pos: usize| {
        1 + b[..pos.min(b.len())]
            .iter()
            .filter(|&&c| c == b'\n')
            .count()
    };
    let find = |from: usize, pat: &[u8]| {
        b.get(from..)
            .and_then(|s| s.windows(pat.len()).position(|w| w == pat))
            .map(|p| from + p)
    };
    let mut stack: Vec<(&str, usize)> = Vec::new(); // (tag name, line it opened on)
    let mut roots = 0usize;
    let mut i = 0;
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        let start = i;
        let rest = &b[i..];
        let (close, what) = if rest.starts_with(b"<!--") {
            (find(i + 4, b"-->").map(|p| p + 3), "comment")
        } else if rest.starts_with(b"<![CDATA[") {
            (find(i + 9, b"]]>").map(|p| p + 3), "CDATA section")
        } else if rest.starts_with(b"<?") {
            (find(i + 2, b"?>").map(|p| p + 2), "processing instruction")
        } else if rest.starts_with(b"<!") {
            (find(i + 2, b">").map(|p| p + 1), "declaration")
        } else {
            // A tag: scan to its '>' outside quotes.
            let mut j = i + 1;
            let mut quote = None;
            while j < b.len() {
                match (quote, b[j]) {
                    (None, b'"' | b'\'') => quote = Some(b[j]),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'<') => {
                        return Some((line_at(start), "a tag is not closed with '>'".into()))
                    }
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            if j >= b.len() {
                let why = if quote.is_some() {
                    "an attribute value's quote is not closed"
                } else {
                    "a tag is not closed with '>'"
                };
                return Some((line_at(start), why.into()));
            }
            let body = &xml[i + 1..j];
            let closing = body.starts_with('/');
            let self_closing = body.ends_with('/');
            let name_part = body.trim_start_matches('/');
            let name_end = name_part
                .find(|c: char| c.is_whitespace() || c == '/')
                .unwrap_or(name_part.len());
            let name = &name_part[..name_end];
            if name.is_empty() {
                return Some((line_at(start), "a tag has no name".into()));
            }
            let tag = |depth| Tag {
                name,
                body,
                start,
                end: j + 1,
                line: line_at(start),
                closing,
                self_closing,
                depth,
            };
            if closing {
                match stack.pop() {
                    Some((open, _)) if open == name => on_tag(tag(stack.len())),
                    Some((open, open_line)) => {
                        return Some((
                            line_at(start),
                            format!(
                                "</{name}> does not close <{open}> (opened at line {open_line})"
                            ),
                        ))
                    }
                    None => return Some((line_at(start), format!("</{name}> closes no open tag"))),
                }
            } else {
                if stack.is_empty() {
                    roots += 1;
                }
                on_tag(tag(stack.len()));
                if !self_closing {
                    stack.push((name, line_at(start)));
                }
            }
            if roots > 1 {
                return Some((line_at(start), "more than one root element".into()));
            }
            i = j + 1;
            continue;
        };
        match close {
            Some(end) => i = end,
            None => return Some((line_at(start), format!("a {what} is not closed"))),
        }
    }
    if let Some(&(name, line)) = stack.last() {
        return Some((line, format!("<{name}> is never closed")));
    }
    if roots == 0 {
        return Some((line_at(b.len()), "no root element".into()));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::first_error;

    #[test]
    fn well_formed_passes() {
        let xml = "<?xml version=\"1.0\"?>\n<!-- c <x> -->\n<robot name=\"a>b\">\n<link name='l'/>\n</robot>\n";
        assert_eq!(first_error(xml), None);
    }

    #[test]
    fn children_of_the_root() {
        let xml = "<robot name=\"r\">\n  <link name=\"a\">\n    <visual/>\n  </link>\n  <joint name='j' type=\"fixed\"/>\n</robot>";
        let top = super::top_elements(xml);
        assert_eq!(top.len(), 2);
        assert_eq!(
            (top[0].tag, top[0].name, top[0].line),
            ("link", Some("a"), 2)
        );
        assert_eq!(top[0].text, "<link name=\"a\">\n    <visual/>\n  </link>");
        assert_eq!(
            (top[1].tag, top[1].name, top[1].line),
            ("joint", Some("j"), 5)
        );
        assert_eq!(
            super::attribute("link xname=\"no\" name = 'yes'", "name"),
            Some("yes")
        );
    }

    #[test]
    fn lines_of_errors() {
        assert_eq!(first_error("<a>\n<b>\n</a>").map(|e| e.0), Some(3));
        assert_eq!(first_error("<a>\n\n<b>\n").map(|e| e.0), Some(3));
        assert_eq!(first_error("<a>\n<b x=\"1>\n</a>").map(|e| e.0), Some(2));
        assert_eq!(first_error("<a>\n<!-- x\n</a>").map(|e| e.0), Some(2));
        assert_eq!(first_error("<a/>\n<b/>").map(|e| e.0), Some(2));
    }
}
