//! A small, forgiving scan of the URDF's XML text: elements with their attributes, parents and lines.
//!
//! urdf-rs reports problems without saying where they are ("missing field `velocity`"); this scan
//! finds the element and line it means, and tells xacro sources apart before they reach the parser.

/// One element of the document.
#[derive(Debug, Clone)]
pub(crate) struct Elem {
    /// Tag name, with any prefix (`xacro:property`).
    pub name: String,
    /// Attributes in order, values with the five predefined entities decoded.
    pub attrs: Vec<(String, String)>,
    /// 1-based line of the `<`.
    pub line: usize,
    /// Index of the parent element.
    pub parent: Option<usize>,
}

impl Elem {
    /// The value of an attribute.
    pub fn attr(&self, key: &str) -> Option<&str> {
        self.attrs.iter().find(|(k, _)| k == key).map(|(_, v)| v.as_str())
    }
}

/// The scanned document.
#[derive(Debug, Clone, Default)]
pub(crate) struct Doc {
    /// Elements in document order.
    pub elems: Vec<Elem>,
    /// The first syntax problem: line and message.
    pub error: Option<(usize, String)>,
}

impl Doc {
    /// Scan a document. Never fails: a syntax problem is recorded and the scan stops there.
    pub fn scan(text: &str) -> Doc {
        let mut doc = Doc::default();
        let b = text.as_bytes();
        let mut i = 0usize;
        let mut line = 1usize;
        let mut stack: Vec<usize> = Vec::new();
        let mut closed_root = false;
        let count_lines = |s: &[u8]| s.iter().filter(|&&c| c == b'\n').count();
        while i < b.len() {
            if b[i] != b'<' {
                if b[i] == b'\n' {
                    line += 1;
                }
                i += 1;
                continue;
            }
            let rest = &text[i..];
            let skip_to = |end: &str| rest.find(end).map(|p| p + end.len());
            let skipped = if rest.starts_with("<!--") {
                Some(skip_to("-->"))
            } else if rest.starts_with("<![CDATA[") {
                Some(skip_to("]]>"))
            } else if rest.starts_with("<?") {
                Some(skip_to("?>"))
            } else if rest.starts_with("<!") {
                Some(skip_to(">"))
            } else {
                None
            };
            if let Some(end) = skipped {
                match end {
                    Some(n) => {
                        line += count_lines(&b[i..i + n]);
                        i += n;
                        continue;
                    }
                    None => {
                        doc.error = Some((line, "a comment, CDATA section or declaration is never closed".into()));
                        return doc;
                    }
                }
            }
            let Some(len) = tag_len(rest) else {
                doc.error = Some((line, "a tag is never closed with `>`".into()));
                return doc;
            };
            let tag = &rest[1..len - 1];
            let start_line = line;
            line += count_lines(&b[i..i + len]);
            i += len;
            if let Some(close) = tag.strip_prefix('/') {
                let name = close.trim();
                match stack.pop() {
                    Some(open) if doc.elems[open].name == name => {
                        if stack.is_empty() {
                            closed_root = true;
                        }
                    }
                    Some(open) => {
                        doc.error = Some((
                            start_line,
                            format!(
                                "`</{name}>` closes `<{}>` opened on line {}: elements are not properly nested",
                                doc.elems[open].name, doc.elems[open].line
                            ),
                        ));
                        return doc;
                    }
                    None => {
                        doc.error = Some((start_line, format!("`</{name}>` closes nothing")));
                        return doc;
                    }
                }
                continue;
            }
            let self_closing = tag.ends_with('/');
            let body = if self_closing { &tag[..tag.len() - 1] } else { tag };
            let (name, attrs) = match parse_tag(body) {
                Ok(x) => x,
                Err(m) => {
                    doc.error = Some((start_line, m));
                    return doc;
                }
            };
            if stack.is_empty() && (closed_root || !doc.elems.is_empty()) {
                doc.error = Some((
                    start_line,
                    format!("`<{name}>` follows the end of the document element"),
                ));
                return doc;
            }
            doc.elems.push(Elem {
                name,
                attrs,
                line: start_line,
                parent: stack.last().copied(),
            });
            if self_closing {
                if stack.is_empty() {
                    closed_root = true;
                }
            } else {
                stack.push(doc.elems.len() - 1);
            }
        }
        if doc.error.is_none() {
            if let Some(&open) = stack.last() {
                let e = &doc.elems[open];
                doc.error = Some((e.line, format!("`<{}>` is never closed", e.name)));
            } else if doc.elems.is_empty() {
                doc.error = Some((line, "no elements found".into()));
            }
        }
        doc
    }

    /// The top-level element (a child of the document element) an element belongs to.
    pub fn top(&self, mut i: usize) -> Option<usize> {
        loop {
            let p = self.elems.get(i)?.parent?;
            if self.elems.get(p)?.parent.is_none() {
                return Some(i);
            }
            i = p;
        }
    }

    /// Whether an element lies inside a `<link>`, `<joint>` or `<material>` at the top level (what
    /// urdf-rs reads; `<gazebo>` and other extensions are ignored by it).
    pub fn read_by_urdf_rs(&self, i: usize) -> bool {
        self.top(i)
            .map(|t| matches!(self.elems[t].name.as_str(), "link" | "joint" | "material"))
            .unwrap_or(false)
    }

    /// A readable name of an element: ``joint `j` > <limit>``.
    pub fn describe(&self, i: usize) -> String {
        let e = &self.elems[i];
        let own = match e.attr("name") {
            Some(n) if matches!(e.name.as_str(), "link" | "joint" | "material") => format!("{} `{n}`", e.name),
            _ => format!("<{}>", e.name),
        };
        match self.top(i) {
            Some(t) if t != i => format!("{} > {own}", self.describe(t)),
            _ => own,
        }
    }

    /// Line of the first element matching.
    pub fn line_of(&self, pred: impl Fn(&Elem) -> bool) -> Option<usize> {
        self.elems.iter().find(|e| pred(e)).map(|e| e.line)
    }
}

/// Length of a tag starting at `<`, up to and including its `>`, skipping `>` inside quotes.
fn tag_len(s: &str) -> Option<usize> {
    let mut quote: Option<char> = None;
    for (k, c) in s.char_indices().skip(1) {
        match (quote, c) {
            (Some(q), c) if c == q => quote = None,
            (Some(_), _) => {}
            (None, '"' | '\'') => quote = Some(c),
            (None, '>') => return Some(k + 1),
            (None, '<') => return None,
            _ => {}
        }
    }
    None
}

type Attrs = Vec<(String, String)>;

fn parse_tag(body: &str) -> Result<(String, Attrs), String> {
    let body = body.trim_end();
    let name_end = body.find(|c: char| c.is_whitespace()).unwrap_or(body.len());
    let name = body[..name_end].to_string();
    if name.is_empty() {
        return Err("a tag has no name".into());
    }
    let mut attrs = Vec::new();
    let mut rest = body[name_end..].trim_start();
    while !rest.is_empty() {
        let Some(eq) = rest.find('=') else {
            return Err(format!(
                "in `<{name}>`: `{rest}` is not an attribute (expected key=\"value\")"
            ));
        };
        let key = rest[..eq].trim().to_string();
        let after = rest[eq + 1..].trim_start();
        let Some(q) = after.chars().next().filter(|c| *c == '"' || *c == '\'') else {
            return Err(format!("in `<{name}>`: the value of `{key}` is not quoted"));
        };
        let Some(close) = after[1..].find(q) else {
            return Err(format!("in `<{name}>`: the value of `{key}` is never closed"));
        };
        if key.is_empty() || key.contains(char::is_whitespace) {
            return Err(format!("in `<{name}>`: bad attribute name `{key}`"));
        }
        attrs.push((key, decode(&after[1..1 + close])));
        rest = after[close + 2..].trim_start();
    }
    Ok((name, attrs))
}

fn decode(v: &str) -> String {
    v.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// Evidence that the text is a xacro source, with its line.
pub(crate) fn xacro_evidence(doc: &Doc, extension_is_xacro: bool) -> Option<(Option<usize>, String)> {
    for e in &doc.elems {
        if let Some((k, _)) = e.attrs.iter().find(|(k, _)| k == "xmlns:xacro") {
            return Some((Some(e.line), format!("`{k}` on <{}>", e.name)));
        }
        if e.name.starts_with("xacro:") {
            return Some((Some(e.line), format!("<{}>", e.name)));
        }
        if let Some((k, v)) = e.attrs.iter().find(|(_, v)| v.contains("${") || v.contains("$(")) {
            return Some((
                Some(e.line),
                format!("the expression `{v}` in attribute `{k}` of <{}>", e.name),
            ));
        }
    }
    extension_is_xacro.then(|| (None, "the `.xacro` extension".to_string()))
}

/// Where a urdf-rs error points: element description, attribute, line and a rewritten message.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Located {
    /// The element.
    pub element: Option<String>,
    /// The attribute.
    pub attribute: Option<String>,
    /// Its line.
    pub line: Option<usize>,
    /// What is wrong and what would be valid.
    pub message: String,
}

/// Required attributes (or child elements) of the elements urdf-rs reads.
const REQUIRED: &[(&str, &[&str])] = &[
    ("link", &["name"]),
    ("joint", &["name", "type", "parent", "child"]),
    ("parent", &["link"]),
    ("child", &["link"]),
    ("limit", &["velocity"]),
    ("mass", &["value"]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"]),
    ("inertial", &["mass", "inertia"]),
    ("visual", &["geometry"]),
    ("collision", &["geometry"]),
    ("box", &["size"]),
    ("cylinder", &["radius", "length"]),
    ("capsule", &["radius", "length"]),
    ("sphere", &["radius"]),
    ("mesh", &["filename"]),
    ("axis", &["xyz"]),
    ("color", &["rgba"]),
    ("material", &["name"]),
    ("texture", &["filename"]),
    ("mimic", &["joint"]),
    ("safety_controller", &["k_velocity"]),
];

/// Attributes urdf-rs reads as one number.
const FLOATS: &[&str] = &[
    "value",
    "radius",
    "length",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "multiplier",
    "offset",
    "rising",
    "falling",
    "damping",
    "friction",
    "soft_lower_limit",
    "soft_upper_limit",
    "k_position",
    "k_velocity",
];

/// Attributes urdf-rs reads as a vector, with their length.
const VECTORS: &[(&str, usize)] = &[("xyz", 3), ("rpy", 3), ("size", 3), ("scale", 3), ("rgba", 4)];

/// Find the element a urdf-rs error message is about.
pub(crate) fn locate(doc: &Doc, message: &str) -> Located {
    let found = |i: usize, attribute: Option<&str>, message: String| Located {
        element: Some(doc.describe(i)),
        attribute: attribute.map(str::to_string),
        line: Some(doc.elems[i].line),
        message,
    };
    let urdf_elems = || (0..doc.elems.len()).filter(|&i| doc.read_by_urdf_rs(i));
    let child_names = |i: usize| -> Vec<&str> {
        doc.elems
            .iter()
            .filter(|e| e.parent == Some(i))
            .map(|e| e.name.as_str())
            .collect()
    };
    let is_top = |i: usize| doc.top(i) == Some(i);
    let field_missing = |i: usize, f: &str| doc.elems[i].attr(f).is_none() && !child_names(i).contains(&f);

    if let Some(field) = between(message, "missing field `", "`") {
        for i in urdf_elems() {
            let e = &doc.elems[i];
            // `<link>` and `<joint>` only count at the top level; `<limit>` only in a joint
            if matches!(e.name.as_str(), "link" | "joint") && !is_top(i) {
                continue;
            }
            if e.name == "limit" && doc.top(i).map(|t| doc.elems[t].name.as_str()) != Some("joint") {
                continue;
            }
            let Some((_, req)) = REQUIRED.iter().find(|(n, _)| *n == e.name) else {
                continue;
            };
            if req.contains(&field.as_str()) && field_missing(i, &field) {
                let what = if matches!(field.as_str(), "parent" | "child" | "geometry" | "mass" | "inertia") {
                    format!("a `<{field}>` element is required")
                } else if field == "velocity" {
                    "the `velocity` attribute is missing: urdf-rs requires it on every <limit> \
                     (add e.g. velocity=\"1.0\", or declare <robot version=\"1.2\"> where it defaults to no limit)"
                        .to_string()
                } else {
                    format!("the `{field}` attribute is missing (it is required)")
                };
                let attr = (!matches!(field.as_str(), "parent" | "child" | "geometry" | "mass" | "inertia"))
                    .then_some(field.as_str());
                return found(i, attr, what);
            }
        }
    }
    if let Some(value) = between(message, "for [", "]") {
        if message.contains("Wrong vector element count") {
            for i in urdf_elems() {
                let e = &doc.elems[i];
                for (k, v) in &e.attrs {
                    let Some((_, n)) = VECTORS.iter().find(|(a, _)| a == k) else {
                        continue;
                    };
                    if v == &value || v.trim() == value.trim() {
                        let got = v.split_whitespace().filter(|s| s.parse::<f64>().is_ok()).count();
                        if got != *n {
                            let hint = if v.contains(',') {
                                " (commas are not separators)"
                            } else {
                                ""
                            };
                            return found(
                                i,
                                Some(k),
                                format!("attribute `{k}=\"{v}\"` must be {n} numbers separated by spaces{hint}"),
                            );
                        }
                    }
                }
            }
        }
    }
    if message.contains("float") {
        for i in urdf_elems() {
            for (k, v) in &doc.elems[i].attrs {
                if FLOATS.contains(&k.as_str()) && v.trim().parse::<f64>().is_err() {
                    return found(i, Some(k), format!("attribute `{k}=\"{v}\"` must be a number"));
                }
            }
        }
    }
    if let Some(variant) = between(message, "unknown variant `", "`") {
        let expected = message.split("expected ").nth(1).unwrap_or("").to_string();
        for i in urdf_elems() {
            let e = &doc.elems[i];
            if e.name == "joint" && is_top(i) && e.attr("type") == Some(variant.as_str()) {
                return found(
                    i,
                    Some("type"),
                    format!("joint type `{variant}` is not one of {expected}"),
                );
            }
            let in_geometry = e.parent.map(|p| doc.elems[p].name == "geometry").unwrap_or(false);
            if in_geometry && e.name == variant {
                return found(i, None, format!("geometry `<{variant}>` is not one of {expected}"));
            }
        }
    }
    // messages urdf-rs writes itself name the joint: point at it
    if let Some(joint) = between(message, "joint [", "]") {
        if let Some(i) = urdf_elems().find(|&i| is_top(i) && doc.elems[i].attr("name") == Some(joint.as_str())) {
            return found(i, None, message.to_string());
        }
    }
    Located {
        element: None,
        attribute: None,
        line: None,
        message: format!("urdf-rs cannot read the file: {message}"),
    }
}

fn between(s: &str, start: &str, end: &str) -> Option<String> {
    let a = s.find(start)? + start.len();
    let b = s[a..].find(end)? + a;
    Some(s[a..b].to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scans_elements_lines_and_parents() {
        let d = Doc::scan("<?xml version=\"1.0\"?>\n<!-- a\n comment -->\n<robot name=\"r\">\n  <link name='a &amp; b'>\n  </link>\n  <joint name=\"j\" type=\"fixed\"><parent link=\"a\"/></joint>\n</robot>\n");
        assert!(d.error.is_none(), "{:?}", d.error);
        let names: Vec<_> = d.elems.iter().map(|e| e.name.as_str()).collect();
        assert_eq!(names, ["robot", "link", "joint", "parent"]);
        assert_eq!(d.elems[1].line, 5);
        assert_eq!(d.elems[1].attr("name"), Some("a & b"));
        assert_eq!(d.elems[3].parent, Some(2));
        assert_eq!(d.describe(3), "joint `j` > <parent>");
    }

    #[test]
    fn reports_bad_nesting_with_line() {
        let d = Doc::scan("<robot>\n<link name=\"a\">\n</robot>\n");
        let (line, m) = d.error.unwrap();
        assert_eq!(line, 3);
        assert!(m.contains("opened on line 2"), "{m}");
        assert!(Doc::scan("").error.is_some());
        assert!(Doc::scan("<robot name=\"x>").error.is_some());
    }

    #[test]
    fn locates_missing_attribute_and_bad_vector() {
        let d = Doc::scan("<robot>\n<joint name=\"j\" type=\"revolute\">\n<limit lower=\"0\"/>\n</joint>\n<material name=\"m\"><color rgba=\"1, 1, 1, 1\"/></material>\n</robot>");
        let l = locate(&d, "missing field `velocity`");
        assert_eq!(l.element.as_deref(), Some("joint `j` > <limit>"));
        assert_eq!((l.attribute.as_deref(), l.line), (Some("velocity"), Some(3)));
        let l = locate(&d, "Wrong vector element count, expected 4 found 1 for [1, 1, 1, 1]");
        assert_eq!((l.attribute.as_deref(), l.line), (Some("rgba"), Some(5)));
        assert!(l.message.contains("commas"), "{}", l.message);
        assert_eq!(locate(&d, "something else").element, None);
    }
}
