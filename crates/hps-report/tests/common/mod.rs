//! A tiny XML well-formedness checker and element finder for the SVG tests.
//!
//! Enough for what plotters writes: elements, attributes in double quotes,
//! text, comments, the five predefined entities and numeric character references.

#![allow(dead_code)]

/// One element: name, attributes and its own (unescaped, trimmed) text.
#[derive(Debug, Clone)]
pub struct Element {
    pub name: String,
    pub attrs: Vec<(String, String)>,
    pub text: String,
}

impl Element {
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }

    pub fn num(&self, key: &str) -> f64 {
        self.attr(key)
            .unwrap_or_else(|| panic!("{} has no {key}", self.name))
            .parse()
            .unwrap()
    }

    /// Points of a `polyline`.
    pub fn points(&self) -> Vec<(f64, f64)> {
        self.attr("points")
            .unwrap_or("")
            .split_whitespace()
            .map(|p| {
                let (x, y) = p.split_once(',').unwrap();
                (x.parse().unwrap(), y.parse().unwrap())
            })
            .collect()
    }
}

fn unescape(s: &str) -> Result<String, String> {
    let mut out = String::new();
    let mut rest = s;
    while let Some(i) = rest.find('&') {
        out.push_str(&rest[..i]);
        let end = rest[i..]
            .find(';')
            .ok_or_else(|| format!("bare & in {s:?}"))?;
        let ent = &rest[i + 1..i + end];
        out.push(match ent {
            "lt" => '<',
            "gt" => '>',
            "amp" => '&',
            "quot" => '"',
            "apos" => '\'',
            _ if ent.starts_with("#x") => u32::from_str_radix(&ent[2..], 16)
                .ok()
                .and_then(char::from_u32)
                .ok_or_else(|| format!("bad reference &{ent};"))?,
            _ if ent.starts_with('#') => ent[1..]
                .parse()
                .ok()
                .and_then(char::from_u32)
                .ok_or_else(|| format!("bad reference &{ent};"))?,
            _ => return Err(format!("unknown entity &{ent};")),
        });
        rest = &rest[i + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn is_name(s: &str) -> bool {
    !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '-' | '_' | ':' | '.'))
}

fn parse_tag(body: &str) -> Result<(String, Vec<(String, String)>), String> {
    let body = body.trim();
    let name_end = body.find(char::is_whitespace).unwrap_or(body.len());
    let name = &body[..name_end];
    if !is_name(name) {
        return Err(format!("bad element name {name:?}"));
    }
    let mut attrs = Vec::new();
    let mut rest = body[name_end..].trim_start();
    while !rest.is_empty() {
        let eq = rest
            .find('=')
            .ok_or_else(|| format!("attribute without value in <{name}>"))?;
        let key = rest[..eq].trim();
        if !is_name(key) {
            return Err(format!("bad attribute name {key:?} in <{name}>"));
        }
        let after = rest[eq + 1..].trim_start();
        let after = after
            .strip_prefix('"')
            .ok_or_else(|| format!("unquoted attribute {key} in <{name}>"))?;
        let close = after
            .find('"')
            .ok_or_else(|| format!("unterminated attribute {key}"))?;
        let raw = &after[..close];
        if raw.contains('<') {
            return Err(format!("'<' in attribute {key}"));
        }
        if attrs.iter().any(|(k, _): &(String, String)| k == key) {
            return Err(format!("duplicate attribute {key} in <{name}>"));
        }
        attrs.push((key.to_owned(), unescape(raw)?));
        rest = after[close + 1..].trim_start();
    }
    Ok((name.to_owned(), attrs))
}

/// Checks that `doc` is well-formed (one root, balanced tags, clean text and
/// attributes) and returns all its elements in document order.
pub fn parse(doc: &str) -> Result<Vec<Element>, String> {
    let mut elements: Vec<Element> = Vec::new();
    let mut stack: Vec<(String, usize)> = Vec::new();
    let mut roots = 0;
    let mut rest = doc;
    while !rest.is_empty() {
        let Some(lt) = rest.find('<') else {
            if !rest.trim().is_empty() && stack.is_empty() {
                return Err("text after the root element".into());
            }
            break;
        };
        let text = &rest[..lt];
        if text.contains('>') {
            return Err(format!("stray '>' in text {text:?}"));
        }
        let text = unescape(text)?;
        match stack.last() {
            Some(&(_, idx)) => elements[idx].text.push_str(text.trim()),
            None if !text.trim().is_empty() => return Err("text outside the root".into()),
            None => {}
        }
        rest = &rest[lt..];
        if let Some(r) = rest.strip_prefix("<!--") {
            let end = r.find("-->").ok_or("unterminated comment")?;
            rest = &r[end + 3..];
            continue;
        }
        if let Some(r) = rest.strip_prefix("<?") {
            let end = r.find("?>").ok_or("unterminated declaration")?;
            rest = &r[end + 2..];
            continue;
        }
        let gt = rest.find('>').ok_or("unterminated tag")?;
        let tag = &rest[1..gt];
        rest = &rest[gt + 1..];
        if let Some(name) = tag.strip_prefix('/') {
            let (open, _) = stack
                .pop()
                .ok_or_else(|| format!("</{name}> without opening tag"))?;
            if open != name.trim() {
                return Err(format!("<{open}> closed by </{}>", name.trim()));
            }
            continue;
        }
        let (self_closing, body) = match tag.strip_suffix('/') {
            Some(b) => (true, b),
            None => (false, tag),
        };
        let (name, attrs) = parse_tag(body)?;
        if stack.is_empty() {
            roots += 1;
            if roots > 1 {
                return Err("more than one root element".into());
            }
        }
        elements.push(Element {
            name: name.clone(),
            attrs,
            text: String::new(),
        });
        if !self_closing {
            stack.push((name, elements.len() - 1));
        }
    }
    if let Some((open, _)) = stack.pop() {
        return Err(format!("<{open}> never closed"));
    }
    if roots != 1 {
        return Err("no root element".into());
    }
    Ok(elements)
}

/// Parses, panicking with the checker's message if the document is malformed.
pub fn elements(doc: &str) -> Vec<Element> {
    parse(doc).unwrap_or_else(|e| panic!("malformed SVG: {e}"))
}

/// Texts of all `<text>` elements.
pub fn texts(doc: &str) -> Vec<String> {
    elements(doc)
        .into_iter()
        .filter(|e| e.name == "text")
        .map(|e| e.text)
        .collect()
}

/// The plot frames: unfilled black rectangles, as `(x, y, width, height)`.
pub fn frames(doc: &str) -> Vec<(f64, f64, f64, f64)> {
    elements(doc)
        .into_iter()
        .filter(|e| {
            e.name == "rect"
                && e.attr("fill") == Some("none")
                && e.attr("stroke") == Some("#000000")
        })
        .map(|e| (e.num("x"), e.num("y"), e.num("width"), e.num("height")))
        .collect()
}

/// Plot areas as plotters lays them out, independent of the data mapping:
/// `(left, top, right, bottom)` pixel bounds, from the black axis lines that
/// plotters draws along the label areas (y axis one pixel left of the plot,
/// x axis one pixel below it). Only panels with both axes are returned.
pub fn axis_boxes(doc: &str) -> Vec<(f64, f64, f64, f64)> {
    let lines: Vec<Vec<(f64, f64)>> = elements(doc)
        .into_iter()
        .filter(|e| e.name == "polyline" && e.attr("stroke") == Some("#000000"))
        .map(|e| e.points())
        .filter(|p| p.len() == 2)
        .collect();
    let y_axes: Vec<_> = lines
        .iter()
        .filter(|p| p[0].0 == p[1].0 && (p[0].1 - p[1].1).abs() > 40.0)
        .collect();
    let x_axes: Vec<_> = lines
        .iter()
        .filter(|p| p[0].1 == p[1].1 && (p[0].0 - p[1].0).abs() > 40.0)
        .collect();
    y_axes
        .iter()
        .filter_map(|y| {
            let bottom = y[0].1.max(y[1].1);
            let x = x_axes.iter().find(|x| x[0].1 == bottom + 1.0)?;
            Some((y[0].0 + 1.0, y[0].1.min(y[1].1), x[0].0.max(x[1].0), bottom))
        })
        .collect()
}

#[test]
fn checker_refuses_malformed_documents() {
    // Each case breaks one rule the checker must catch.
    for bad in [
        "<svg><g></svg>",
        "<svg></g></svg>",
        "<svg a=1></svg>",
        "<svg>a & b</svg>",
        "<svg/><svg/>",
        "<svg><text>1 < 2</text></svg>",
        "<svg a=\"1\" a=\"2\"/>",
    ] {
        assert!(parse(bad).is_err(), "accepted {bad:?}");
    }
    let ok = parse("<svg x=\"&lt;1&gt;\"><text>a &amp; b</text><g/></svg>").unwrap();
    assert_eq!(ok[0].attr("x"), Some("<1>"));
    assert_eq!(ok[1].text, "a & b");
}
