//! Node models: a node's registration ID, kind and ports, as Groot2's `<TreeNodesModel>` has them.

use crate::value::PortValue;

/// What kind of node a model describes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NodeKind {
    /// Has one or more children.
    Control,
    /// Has exactly one child.
    Decorator,
    /// A leaf that acts.
    Action,
    /// A leaf that checks.
    Condition,
    /// A `<SubTree>` node.
    SubTree,
}

impl NodeKind {
    /// The lower-case name used by monitors: `control`, `decorator`, `action`, `condition`, `subtree`.
    pub fn as_str(self) -> &'static str {
        match self {
            NodeKind::Control => "control",
            NodeKind::Decorator => "decorator",
            NodeKind::Action => "action",
            NodeKind::Condition => "condition",
            NodeKind::SubTree => "subtree",
        }
    }

    /// The element name in `<TreeNodesModel>` (`Action`, `Condition`, …).
    pub fn xml_tag(self) -> &'static str {
        match self {
            NodeKind::Control => "Control",
            NodeKind::Decorator => "Decorator",
            NodeKind::Action => "Action",
            NodeKind::Condition => "Condition",
            NodeKind::SubTree => "SubTree",
        }
    }

    /// Parses a `<TreeNodesModel>` element name.
    pub fn from_xml_tag(tag: &str) -> Option<Self> {
        Some(match tag {
            "Control" => NodeKind::Control,
            "Decorator" => NodeKind::Decorator,
            "Action" => NodeKind::Action,
            "Condition" => NodeKind::Condition,
            "SubTree" => NodeKind::SubTree,
            _ => return None,
        })
    }
}

/// Which way a port carries data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PortDirection {
    /// Read by the node.
    Input,
    /// Written by the node.
    Output,
    /// Read and written.
    InOut,
}

impl PortDirection {
    fn xml_tag(self) -> &'static str {
        match self {
            PortDirection::Input => "input_port",
            PortDirection::Output => "output_port",
            PortDirection::InOut => "inout_port",
        }
    }

    /// Parses `input_port`, `output_port` or `inout_port`.
    pub fn from_xml_tag(tag: &str) -> Option<Self> {
        Some(match tag {
            "input_port" => PortDirection::Input,
            "output_port" => PortDirection::Output,
            "inout_port" => PortDirection::InOut,
            _ => return None,
        })
    }
}

/// Checks that a literal parses for a port's type.
pub type LiteralCheck = fn(&str) -> Result<(), String>;

fn check_as<T: PortValue>(text: &str) -> Result<(), String> {
    T::parse_port(text).map(|_| ())
}

/// One port of a node model.
#[derive(Debug, Clone)]
pub struct PortModel {
    /// The attribute name.
    pub name: String,
    /// Input, output or both.
    pub direction: PortDirection,
    /// The type name shown to users (`double`, `Pose`, …).
    pub type_name: String,
    /// The default used when the attribute is absent.
    pub default: Option<String>,
    /// What the port means.
    pub description: String,
    /// False for inputs that may be left out although they have no default.
    pub required: bool,
    /// Checks literals before the first tick (`None`: any text is accepted).
    pub check: Option<LiteralCheck>,
}

/// A node's model: registration ID, kind, ports.
#[derive(Debug, Clone)]
pub struct NodeModel {
    /// Registration ID (`Sequence`, `PickObject`, …).
    pub id: String,
    /// Control, decorator, action, condition or subtree.
    pub kind: NodeKind,
    /// Ports in declaration order.
    pub ports: Vec<PortModel>,
    /// What the node does.
    pub description: String,
}

impl NodeModel {
    /// A model with no ports.
    pub fn new(kind: NodeKind, id: &str) -> Self {
        Self {
            id: id.to_string(),
            kind,
            ports: Vec::new(),
            description: String::new(),
        }
    }

    /// An action model.
    pub fn action(id: &str) -> Self {
        Self::new(NodeKind::Action, id)
    }

    /// A control model (children: one or more), for [`Registry::register_custom`](crate::Registry::register_custom).
    pub fn control(id: &str) -> Self {
        Self::new(NodeKind::Control, id)
    }

    /// A decorator model (exactly one child), for [`Registry::register_custom`](crate::Registry::register_custom).
    pub fn decorator(id: &str) -> Self {
        Self::new(NodeKind::Decorator, id)
    }

    /// A condition model.
    pub fn condition(id: &str) -> Self {
        Self::new(NodeKind::Condition, id)
    }

    /// Sets the description.
    pub fn describe(mut self, description: &str) -> Self {
        self.description = description.to_string();
        self
    }

    fn port<T: PortValue>(
        mut self,
        name: &str,
        direction: PortDirection,
        description: &str,
    ) -> Self {
        self.ports.push(PortModel {
            name: name.to_string(),
            direction,
            type_name: T::type_name(),
            default: None,
            description: description.to_string(),
            required: direction != PortDirection::Output,
            check: Some(check_as::<T>),
        });
        self
    }

    /// A required input port of type `T`.
    pub fn input<T: PortValue>(self, name: &str, description: &str) -> Self {
        self.port::<T>(name, PortDirection::Input, description)
    }

    /// An input port with a default literal.
    pub fn input_default<T: PortValue>(
        mut self,
        name: &str,
        default: &str,
        description: &str,
    ) -> Self {
        self = self.port::<T>(name, PortDirection::Input, description);
        if let Some(p) = self.ports.last_mut() {
            p.default = Some(default.to_string());
            p.required = false;
        }
        self
    }

    /// An input port that may be left out (the node checks with `ctx.has_input`).
    pub fn input_optional<T: PortValue>(mut self, name: &str, description: &str) -> Self {
        self = self.port::<T>(name, PortDirection::Input, description);
        if let Some(p) = self.ports.last_mut() {
            p.required = false;
        }
        self
    }

    /// An output port of type `T`.
    pub fn output<T: PortValue>(self, name: &str, description: &str) -> Self {
        self.port::<T>(name, PortDirection::Output, description)
    }

    /// An input/output port of type `T`.
    pub fn inout<T: PortValue>(mut self, name: &str, description: &str) -> Self {
        self = self.port::<T>(name, PortDirection::InOut, description);
        if let Some(p) = self.ports.last_mut() {
            p.required = false;
        }
        self
    }

    /// An untyped port (any literal accepted), as declared in a file's `<TreeNodesModel>`.
    pub fn untyped_port(
        mut self,
        name: &str,
        direction: PortDirection,
        type_name: &str,
        default: Option<&str>,
    ) -> Self {
        self.ports.push(PortModel {
            name: name.to_string(),
            direction,
            type_name: type_name.to_string(),
            default: default.map(str::to_string),
            description: String::new(),
            required: false,
            check: None,
        });
        self
    }

    /// The port called `name`.
    pub fn port_named(&self, name: &str) -> Option<&PortModel> {
        self.ports.iter().find(|p| p.name == name)
    }

    /// This model as one `<Action ID=…>…</Action>` element of `<TreeNodesModel>`.
    pub fn to_xml(&self) -> String {
        let mut out = format!(
            "    <{} ID=\"{}\"",
            self.kind.xml_tag(),
            xml_escape(&self.id)
        );
        if self.ports.is_empty() && self.description.is_empty() {
            out.push_str("/>\n");
            return out;
        }
        out.push_str(">\n");
        for p in &self.ports {
            out.push_str(&format!(
                "      <{} name=\"{}\" type=\"{}\"",
                p.direction.xml_tag(),
                xml_escape(&p.name),
                xml_escape(&p.type_name)
            ));
            if let Some(d) = &p.default {
                out.push_str(&format!(" default=\"{}\"", xml_escape(d)));
            }
            if p.description.is_empty() {
                out.push_str("/>\n");
            } else {
                out.push_str(&format!(
                    ">{}</{}>\n",
                    xml_escape(&p.description),
                    p.direction.xml_tag()
                ));
            }
        }
        if !self.description.is_empty() {
            // BehaviorTree.CPP keeps a node's free-form facts as metadata
            // (`TreeNodeManifest::metadata`), which Groot2 shows and keeps.
            out.push_str(&format!(
                "      <MetadataFields>\n        <Metadata description=\"{}\"/>\n      </MetadataFields>\n",
                xml_escape(&self.description)
            ));
        }
        out.push_str(&format!("    </{}>\n", self.kind.xml_tag()));
        out
    }
}

/// `<root BTCPP_format="4"><TreeNodesModel>…</TreeNodesModel></root>` for these models, which
/// Groot2 imports ("Import models from file").
pub fn tree_nodes_model_xml<'a>(models: impl IntoIterator<Item = &'a NodeModel>) -> String {
    let mut out = String::from(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<root BTCPP_format=\"4\">\n  <TreeNodesModel>\n",
    );
    for m in models {
        out.push_str(&m.to_xml());
    }
    out.push_str("  </TreeNodesModel>\n</root>\n");
    out
}

/// `text` escaped for an XML attribute or element: `&`, `<`, `>` and `"` as entities.
pub fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn model_xml_lists_ports_with_types_and_defaults() {
        let m = NodeModel::action("MoveBase")
            .input::<f64>("speed_mps", "how fast")
            .input_default::<u32>("retries", "2", "")
            .output::<String>("result", "");
        let xml = m.to_xml();
        assert!(xml.contains("<Action ID=\"MoveBase\">"));
        assert!(
            xml.contains("<input_port name=\"speed_mps\" type=\"double\">how fast</input_port>")
        );
        assert!(xml.contains("<input_port name=\"retries\" type=\"unsigned int\" default=\"2\"/>"));
        assert!(xml.contains("<output_port name=\"result\" type=\"std::string\"/>"));
    }
}
