//! `mantis fmt`: a tree file written back as canonical XML, its comments kept.
//!
//! Canonical means: one element, comment or text per line, indented by two spaces per level;
//! attributes in the order written, in double quotes, escaped (`&amp;`, `&lt;`, `&gt;`,
//! `&quot;`, and `&#10;`/`&#9;`/`&#13;` for the characters XML would otherwise turn into spaces);
//! an element without children self-closed; text (a port description in `<TreeNodesModel>`)
//! trimmed, on the element's line when it is the only child; whitespace between elements
//! dropped; the XML declaration written as `<?xml version="1.0" encoding="UTF-8"?>` when the
//! file has one. Formatting an already formatted file gives it back unchanged, and the
//! formatted file loads to the same tree (attribute values and text are what the parser read).

use crate::validate::Diagnostic;

use super::document::MAX_DEPTH;

/// `text` (the contents of `file`) as canonical XML.
///
/// # Errors
/// The text is not well-formed XML (with its line and column), uses XML namespaces, or nests
/// elements deeper than the loader accepts.
pub fn format_xml(text: &str, file: &str) -> Result<String, Diagnostic> {
    let diagnostic = |pos: roxmltree::TextPos, message: String| Diagnostic {
        file: file.to_string(),
        line: pos.row,
        column: pos.col,
        message,
        unknown_node: None,
    };
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| diagnostic(e.pos(), format!("not well-formed XML: {e}")))?;
    let mut out = String::with_capacity(text.len());
    if text.trim_start().starts_with("<?xml") {
        out.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    }
    for child in doc.root().children() {
        write_node(&doc, child, 0, &mut out)
            .map_err(|(node, message)| diagnostic(doc.text_pos_at(node.range().start), message))?;
    }
    Ok(out)
}

type NodeError<'a, 'input> = (roxmltree::Node<'a, 'input>, String);

fn write_node<'a, 'input>(
    doc: &roxmltree::Document<'input>,
    node: roxmltree::Node<'a, 'input>,
    depth: usize,
    out: &mut String,
) -> Result<(), NodeError<'a, 'input>> {
    let indent = "  ".repeat(depth);
    match node.node_type() {
        roxmltree::NodeType::Comment => {
            out.push_str(&format!("{indent}<!--{}-->\n", node.text().unwrap_or("")));
        }
        roxmltree::NodeType::PI => {
            if let Some(pi) = node.pi() {
                match pi.value {
                    Some(value) => out.push_str(&format!("{indent}<?{} {value}?>\n", pi.target)),
                    None => out.push_str(&format!("{indent}<?{}?>\n", pi.target)),
                }
            }
        }
        roxmltree::NodeType::Text => {
            let text = node.text().unwrap_or("").trim();
            if !text.is_empty() {
                out.push_str(&format!("{indent}{}\n", escape_text(text)));
            }
        }
        roxmltree::NodeType::Element => write_element(doc, node, depth, &indent, out)?,
        roxmltree::NodeType::Root => {}
    }
    Ok(())
}

fn write_element<'a, 'input>(
    doc: &roxmltree::Document<'input>,
    node: roxmltree::Node<'a, 'input>,
    depth: usize,
    indent: &str,
    out: &mut String,
) -> Result<(), NodeError<'a, 'input>> {
    if depth >= MAX_DEPTH {
        return Err((
            node,
            format!("elements are nested deeper than {MAX_DEPTH} levels"),
        ));
    }
    if node.tag_name().namespace().is_some() || node.attributes().any(|a| a.namespace().is_some()) {
        return Err((
            node,
            "XML namespaces are not part of BehaviorTree.CPP's format; remove the prefix".into(),
        ));
    }
    let name = node.tag_name().name();
    out.push_str(indent);
    out.push('<');
    out.push_str(name);
    for a in node.attributes() {
        out.push_str(&format!(
            " {}=\"{}\"",
            a.name(),
            escape_attribute(a.value())
        ));
    }
    let children: Vec<_> = node
        .children()
        .filter(|c| !(c.is_text() && c.text().is_some_and(|t| t.trim().is_empty())))
        .collect();
    match children.as_slice() {
        [] => out.push_str("/>\n"),
        [only] if only.is_text() => {
            let text = only.text().unwrap_or("").trim();
            out.push_str(&format!(">{}</{name}>\n", escape_text(text)));
        }
        _ => {
            out.push_str(">\n");
            for child in children {
                write_node(doc, child, depth + 1, out)?;
            }
            out.push_str(&format!("{indent}</{name}>\n"));
        }
    }
    Ok(())
}

fn escape_text(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn escape_attribute(value: &str) -> String {
    escape_text(value)
        .replace('"', "&quot;")
        .replace('\n', "&#10;")
        .replace('\t', "&#9;")
        .replace('\r', "&#13;")
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    const MESSY: &str = r#"<?xml version='1.0'?>
<!-- a tree -->
<root BTCPP_format='4' main_tree_to_execute="Main">
    <BehaviorTree   ID="Main"><Sequence>
  <!-- first check -->
  <Script code="a := 1 &amp;&amp; b &lt; 2; s := 'x&quot;y'"/><AlwaysSuccess
     name="ok"></AlwaysSuccess>
    </Sequence></BehaviorTree>
  <TreeNodesModel><Action ID="Grasp"><input_port name="w">
     object width &amp; more </input_port></Action></TreeNodesModel>
</root>
"#;

    const CANONICAL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- a tree -->
<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <Sequence>
      <!-- first check -->
      <Script code="a := 1 &amp;&amp; b &lt; 2; s := 'x&quot;y'"/>
      <AlwaysSuccess name="ok"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Action ID="Grasp">
      <input_port name="w">object width &amp; more</input_port>
    </Action>
  </TreeNodesModel>
</root>
"#;

    #[test]
    fn formatting_is_canonical_keeps_comments_and_is_idempotent() {
        let once = format_xml(MESSY, "messy.xml").unwrap();
        assert_eq!(once, CANONICAL);
        assert_eq!(format_xml(&once, "once.xml").unwrap(), once);
    }

    #[test]
    fn attribute_newlines_survive() {
        let xml = "<root><Script code=\"a := 1&#10;b := 2\"/></root>";
        let out = format_xml(xml, "x.xml").unwrap();
        assert_eq!(
            out,
            "<root>\n  <Script code=\"a := 1&#10;b := 2\"/>\n</root>\n"
        );
    }

    #[test]
    fn malformed_xml_is_an_error_with_its_position() {
        let e = format_xml("<root>\n  <Sequence>\n</root>", "bad.xml").unwrap_err();
        assert_eq!((e.line, e.file.as_str()), (3, "bad.xml"));
        assert!(e.message.contains("not well-formed XML"), "{e}");
        let e = format_xml("<root xmlns:b=\"u\"><b:X/></root>", "ns.xml").unwrap_err();
        assert!(e.message.contains("namespaces"), "{e}");
    }
}
