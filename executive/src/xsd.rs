//! An XML Schema (XSD 1.0) of the tree files a registry loads, for editors: the `<root>`
//! with its `<BehaviorTree>`, `<include>` and `<TreeNodesModel>` children, one element per
//! registered node (built-ins and registered models) with its port attributes (required
//! when loading requires them) and the attributes every node takes, and the explicit forms
//! (`<Action ID=…>`, `<SubTree ID=…>`).
//!
//! The schema checks structure and attribute names; what it cannot say (that a literal parses
//! for a port's type, remappings, scripts, subtree IDs) `mantis check` checks.

use crate::model::{NodeKind, NodeModel, PortDirection, xml_escape as escape};
use crate::registry::Registry;

/// Attributes every node takes besides its ports and BehaviorTree.CPP's pre- and
/// post-conditions (the loader's `SCRIPT_ATTRS`, written after `name`): what Groot2 writes.
const NODE_ATTRIBUTES: [&str; 3] = ["name", "_description", "_uid"];

impl Registry {
    /// The XSD of the tree files this registry loads (`mantis check --xsd`).
    pub fn xsd(&self) -> String {
        let mut out = String::from(HEADER);
        out.push_str(&node_attributes_group());
        let mut names: Vec<&str> = Vec::new();
        for (model, _) in self.entries.values() {
            if model.kind == NodeKind::SubTree {
                continue;
            }
            out.push_str(&node_element(model));
            names.push(&model.id);
        }
        for explicit in ["Action", "Condition", "Control", "Decorator", "SubTree"] {
            if self
                .model(explicit)
                .is_none_or(|m| m.kind == NodeKind::SubTree)
            {
                out.push_str(&explicit_element(explicit));
                names.push(explicit);
            }
        }
        out.push_str("  <xs:group name=\"node\">\n    <xs:choice>\n");
        for name in names {
            out.push_str(&format!("      <xs:element ref=\"{}\"/>\n", escape(name)));
        }
        out.push_str("    </xs:choice>\n  </xs:group>\n</xs:schema>\n");
        out
    }
}

const HEADER: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<!-- The tree files of mantis (BehaviorTree.CPP v4 XML), as `mantis check` prints it with its xsd flag. -->
<xs:schema xmlns:xs="http://www.w3.org/2001/XMLSchema" elementFormDefault="qualified">
  <xs:element name="root">
    <xs:complexType>
      <xs:choice minOccurs="0" maxOccurs="unbounded">
        <xs:element ref="BehaviorTree"/>
        <xs:element ref="include"/>
        <xs:element ref="TreeNodesModel"/>
      </xs:choice>
      <xs:attribute name="BTCPP_format" type="xs:string"/>
      <xs:attribute name="main_tree_to_execute" type="xs:string"/>
    </xs:complexType>
  </xs:element>
  <xs:element name="BehaviorTree">
    <xs:complexType>
      <xs:group ref="node"/>
      <xs:attribute name="ID" type="xs:string" use="required"/>
      <xs:attribute name="_description" type="xs:string"/>
    </xs:complexType>
  </xs:element>
  <xs:element name="include">
    <xs:complexType>
      <xs:attribute name="path" type="xs:string" use="required"/>
      <xs:attribute name="ros_pkg" type="xs:string"/>
    </xs:complexType>
  </xs:element>
  <xs:element name="TreeNodesModel">
    <xs:complexType>
      <xs:sequence>
        <xs:any processContents="skip" minOccurs="0" maxOccurs="unbounded"/>
      </xs:sequence>
    </xs:complexType>
  </xs:element>
  <xs:attributeGroup name="node_attributes">
"#;

/// The children a node of `kind` takes, as an XSD particle.
fn children(kind: NodeKind) -> &'static str {
    match kind {
        NodeKind::Control => {
            "      <xs:group ref=\"node\" minOccurs=\"1\" maxOccurs=\"unbounded\"/>\n"
        }
        NodeKind::Decorator => "      <xs:group ref=\"node\"/>\n",
        NodeKind::Action | NodeKind::Condition | NodeKind::SubTree => "",
    }
}

fn node_element(model: &NodeModel) -> String {
    let mut out = String::new();
    out.push_str(&format!("  <xs:element name=\"{}\">\n", escape(&model.id)));
    if !model.description.is_empty() {
        out.push_str(&format!(
            "    <xs:annotation><xs:documentation>{}</xs:documentation></xs:annotation>\n",
            escape(&model.description)
        ));
    }
    out.push_str("    <xs:complexType>\n");
    out.push_str(children(model.kind));
    for p in &model.ports {
        let required = p.required && p.default.is_none() && p.direction != PortDirection::Output;
        let usage = if required { " use=\"required\"" } else { "" };
        out.push_str(&format!(
            "      <xs:attribute name=\"{}\" type=\"xs:string\"{usage}>\n        <xs:annotation><xs:documentation>{} {}{}</xs:documentation></xs:annotation>\n      </xs:attribute>\n",
            escape(&p.name),
            direction(p.direction),
            escape(&p.type_name),
            if p.description.is_empty() {
                String::new()
            } else {
                format!(": {}", escape(&p.description))
            }
        ));
    }
    out.push_str("      <xs:attributeGroup ref=\"node_attributes\"/>\n");
    out.push_str("    </xs:complexType>\n  </xs:element>\n");
    out
}

/// `<Action ID=…>` and the other explicit forms: any node ID, any port attribute.
fn explicit_element(tag: &str) -> String {
    let kind = NodeKind::from_xml_tag(tag).unwrap_or(NodeKind::Action);
    let extra = if kind == NodeKind::SubTree {
        "      <xs:attribute name=\"_autoremap\" type=\"xs:string\"/>\n"
    } else {
        ""
    };
    format!(
        "  <xs:element name=\"{tag}\">\n    <xs:complexType>\n{}      <xs:attribute name=\"ID\" type=\"xs:string\" use=\"required\"/>\n{extra}      <xs:attributeGroup ref=\"node_attributes\"/>\n      <xs:anyAttribute processContents=\"skip\"/>\n    </xs:complexType>\n  </xs:element>\n",
        children(kind)
    )
}

fn direction(d: PortDirection) -> &'static str {
    match d {
        PortDirection::Input => "input",
        PortDirection::Output => "output",
        PortDirection::InOut => "inout",
    }
}

/// The end of the attribute group every node references (its start ends [`HEADER`]).
fn node_attributes_group() -> String {
    let mut out = String::new();
    let [name, rest @ ..] = NODE_ATTRIBUTES;
    for a in std::iter::once(name)
        .chain(crate::xml::build::SCRIPT_ATTRS)
        .chain(rest)
    {
        out.push_str(&format!(
            "    <xs:attribute name=\"{a}\" type=\"xs:string\"/>\n"
        ));
    }
    out.push_str("  </xs:attributeGroup>\n");
    out
}
