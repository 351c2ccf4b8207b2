//! Reads tree files into owned elements with positions, following `<include path>`.
//!
//! Only regular files up to [`MAX_FILE_BYTES`] are read (a device such as `/dev/zero` or a
//! pipe is refused by its kind, a larger file by its size); a file that is not UTF-8 is
//! reported at the line and column of its first bad byte. Positions are computed in one pass
//! over each line, so a 5 MB file on one line costs what its parse costs.

use std::cell::Cell;
use std::collections::HashMap;
use std::io::Read as _;
use std::path::{Path, PathBuf};

use crate::model::{NodeKind, NodeModel, PortDirection};
use crate::validate::Diagnostic;

/// A place in a source file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Loc {
    pub file: u32,
    pub line: u32,
    pub column: u32,
}

#[derive(Debug, Clone)]
pub(crate) struct Attr {
    pub name: String,
    pub value: String,
    /// Where the value starts.
    pub loc: Loc,
    /// Where the attribute's name starts.
    pub name_loc: Loc,
}

#[derive(Debug, Clone)]
pub(crate) struct Element {
    pub tag: String,
    pub attrs: Vec<Attr>,
    pub children: Vec<Element>,
    pub text: String,
    pub loc: Loc,
}

impl Element {
    pub fn attr(&self, name: &str) -> Option<&Attr> {
        self.attrs.iter().find(|a| a.name == name)
    }
}

/// One `<BehaviorTree ID=…>`.
#[derive(Debug)]
pub(crate) struct TreeDef {
    pub id: String,
    pub root: Option<Element>,
    pub loc: Loc,
}

/// "Did you mean" hints over the tree IDs computed per file.
const MAX_TREE_HINTS: usize = 64;

/// The largest tree file (or include) read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// Everything read from a file and its includes.
#[derive(Debug, Default)]
pub(crate) struct Project {
    pub files: Vec<String>,
    pub trees: Vec<TreeDef>,
    /// Index into `trees` by ID.
    tree_index: HashMap<String, usize>,
    /// How many more "did you mean" hints over all tree IDs may be computed (each costs a
    /// comparison with every tree; a file of many unknown SubTrees gets the first ones).
    hints_left: Cell<usize>,
    /// Models declared in `<TreeNodesModel>` (subtree ports, leaves for Groot2).
    pub models: Vec<(NodeModel, Loc)>,
    /// `main_tree_to_execute` of the top file.
    pub main: Option<(String, Loc)>,
    pub diagnostics: Vec<Diagnostic>,
    /// Canonical paths on the include stack, for cycle detection.
    stack: Vec<PathBuf>,
    loaded: Vec<PathBuf>,
}

impl Project {
    fn new() -> Self {
        Project {
            hints_left: Cell::new(MAX_TREE_HINTS),
            ..Project::default()
        }
    }

    pub fn from_file(path: &Path) -> Self {
        let mut p = Project::new();
        p.read_file(path, None, true);
        p
    }

    pub fn from_str(xml: &str, name: &str) -> Self {
        let mut p = Project::new();
        let file = p.add_file(name);
        let base = std::env::current_dir().unwrap_or_default();
        p.read_text(xml, file, &base, true);
        p
    }

    /// Whether one more hint over the tree IDs may be computed; counts it.
    pub fn take_hint(&self) -> bool {
        let left = self.hints_left.get();
        self.hints_left.set(left.saturating_sub(1));
        left > 0
    }

    /// The tree with ID `id`.
    pub fn tree(&self, id: &str) -> Option<&TreeDef> {
        self.tree_index.get(id).and_then(|&i| self.trees.get(i))
    }

    fn add_file(&mut self, name: &str) -> u32 {
        self.files.push(name.to_string());
        (self.files.len() - 1) as u32
    }

    pub fn diag(&mut self, loc: Loc, message: String) {
        let file = self
            .files
            .get(loc.file as usize)
            .cloned()
            .unwrap_or_default();
        self.diagnostics.push(Diagnostic {
            file,
            line: loc.line,
            column: loc.column,
            message,
            unknown_node: None,
        });
    }

    fn read_file(&mut self, path: &Path, from: Option<Loc>, top: bool) {
        let canonical = path.canonicalize().unwrap_or_else(|_| path.to_path_buf());
        if self.stack.contains(&canonical) {
            let chain: Vec<String> = self
                .stack
                .iter()
                .chain(std::iter::once(&canonical))
                .map(|p| p.display().to_string())
                .collect();
            if let Some(loc) = from {
                self.diag(loc, format!("include cycle: {}", chain.join(" -> ")));
            }
            return;
        }
        if self.loaded.contains(&canonical) {
            return;
        }
        let file = self.add_file(&path.display().to_string());
        let at = from.unwrap_or(Loc {
            file,
            line: 1,
            column: 1,
        });
        let bytes = match read_bounded(path) {
            Ok(b) => b,
            Err(message) => {
                self.diag(at, format!("cannot read {}: {message}", path.display()));
                return;
            }
        };
        let text = match String::from_utf8(bytes) {
            Ok(t) => t,
            Err(e) => {
                let bytes = e.as_bytes();
                let bad = e.utf8_error().valid_up_to();
                let valid = std::str::from_utf8(bytes.get(..bad).unwrap_or_default()).unwrap_or("");
                let loc = LineIndex::new(valid, file).loc(bad);
                let byte = bytes.get(bad).copied().unwrap_or_default();
                self.diag(
                    loc,
                    format!("not UTF-8: byte 0x{byte:02x} starts no UTF-8 character; a tree file is UTF-8 text"),
                );
                return;
            }
        };
        self.stack.push(canonical.clone());
        self.loaded.push(canonical);
        let base = path.parent().map(Path::to_path_buf).unwrap_or_default();
        self.read_text(&text, file, &base, top);
        self.stack.pop();
    }

    fn read_text(&mut self, text: &str, file: u32, base: &Path, top: bool) {
        let doc = match roxmltree::Document::parse(text) {
            Ok(d) => d,
            Err(e) => {
                let pos = e.pos();
                let loc = Loc {
                    file,
                    line: pos.row,
                    column: pos.col,
                };
                self.diag(loc, format!("not well-formed XML: {e}"));
                return;
            }
        };
        let lines = LineIndex::new(text, file);
        let mut too_deep = None;
        let root = convert(&lines, doc.root_element(), 0, &mut too_deep);
        if let Some(loc) = too_deep {
            self.diag(
                loc,
                format!("elements are nested deeper than {MAX_DEPTH} levels"),
            );
            return;
        }
        self.read_root(root, base, top);
    }

    fn read_root(&mut self, root: Element, base: &Path, top: bool) {
        if root.tag != "root" {
            self.diag(
                root.loc,
                format!(
                    "the top element is <{}>; expected <root BTCPP_format=\"4\">",
                    root.tag
                ),
            );
            return;
        }
        match root.attr("BTCPP_format") {
            Some(a) if a.value != "4" => {
                let loc = a.loc;
                let v = a.value.clone();
                self.diag(
                    loc,
                    format!(
                        "BTCPP_format=\"{v}\" is not supported; this loader reads format \"4\""
                    ),
                );
            }
            _ => {}
        }
        if top {
            self.main = root
                .attr("main_tree_to_execute")
                .map(|a| (a.value.clone(), a.loc));
        }
        for child in root.children {
            match child.tag.as_str() {
                "BehaviorTree" => self.read_tree(child),
                "include" => self.read_include(&child, base),
                "TreeNodesModel" => self.read_models(&child),
                other => {
                    let msg = format!(
                        "unknown element <{other}> in <root>; expected <BehaviorTree>, <include> or <TreeNodesModel>"
                    );
                    self.diag(child.loc, msg);
                }
            }
        }
    }

    fn read_tree(&mut self, tree: Element) {
        let Some(id) = tree.attr("ID").map(|a| a.value.clone()) else {
            self.diag(tree.loc, "<BehaviorTree> has no ID attribute".to_string());
            return;
        };
        if let Some(prev) = self.tree(&id) {
            let prev_file = self
                .files
                .get(prev.loc.file as usize)
                .cloned()
                .unwrap_or_default();
            let msg = format!(
                "tree `{id}` is defined twice (first at {prev_file}:{}:{})",
                prev.loc.line, prev.loc.column
            );
            self.diag(tree.loc, msg);
            return;
        }
        let loc = tree.loc;
        self.tree_index.insert(id.clone(), self.trees.len());
        let count = tree.children.len();
        if count != 1 {
            self.diag(
                loc,
                format!(
                    "<BehaviorTree ID=\"{id}\"> must have exactly one child element, found {count}"
                ),
            );
        }
        let root = tree.children.into_iter().next();
        self.trees.push(TreeDef { id, root, loc });
    }

    fn read_include(&mut self, inc: &Element, base: &Path) {
        if inc.attr("ros_pkg").is_some() {
            self.diag(
                inc.loc,
                "<include ros_pkg=…> is not supported; give a path relative to this file"
                    .to_string(),
            );
            return;
        }
        let Some(path) = inc.attr("path") else {
            self.diag(inc.loc, "<include> has no path attribute".to_string());
            return;
        };
        let full = base.join(&path.value);
        let loc = path.loc;
        self.read_file(&full, Some(loc), false);
    }

    fn read_models(&mut self, models: &Element) {
        for m in &models.children {
            let Some(kind) = NodeKind::from_xml_tag(&m.tag) else {
                if m.tag != "MetadataFields" {
                    self.diag(
                        m.loc,
                        format!("unknown element <{}> in <TreeNodesModel>", m.tag),
                    );
                }
                continue;
            };
            let Some(id) = m.attr("ID") else {
                self.diag(m.loc, format!("<{}> in <TreeNodesModel> has no ID", m.tag));
                continue;
            };
            let mut model = NodeModel::new(kind, &id.value);
            for p in &m.children {
                let Some(direction) = PortDirection::from_xml_tag(&p.tag) else {
                    continue;
                };
                let Some(name) = p.attr("name") else {
                    self.diag(p.loc, format!("<{}> has no name", p.tag));
                    continue;
                };
                let type_name = p.attr("type").map_or("", |a| a.value.as_str());
                let default = p.attr("default").map(|a| a.value.as_str());
                model = model.untyped_port(&name.value, direction, type_name, default);
                if let Some(port) = model.ports.last_mut() {
                    port.description = p.text.trim().to_string();
                }
            }
            self.models.push((model, m.loc));
        }
    }
}

/// Reads `path` when it is a regular file of at most [`MAX_FILE_BYTES`]; the reason otherwise.
fn read_bounded(path: &Path) -> Result<Vec<u8>, String> {
    let metadata = std::fs::metadata(path).map_err(|e| e.to_string())?;
    if !metadata.is_file() {
        return Err("not a regular file; trees are read from regular files only".to_owned());
    }
    if metadata.len() > MAX_FILE_BYTES {
        return Err(format!(
            "{} bytes; a tree file may have at most {MAX_FILE_BYTES}",
            metadata.len()
        ));
    }
    let mut bytes = Vec::new();
    // The file may grow between the look and the read: read one byte more than allowed.
    std::fs::File::open(path)
        .and_then(|f| f.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes))
        .map_err(|e| e.to_string())?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(format!("more than {MAX_FILE_BYTES} bytes"));
    }
    Ok(bytes)
}

/// Byte offsets of line starts, so a position costs a binary search; the column is counted
/// on from the position asked for last when it lies before on the same line, so asking for
/// positions in order costs one pass over each line.
struct LineIndex<'a> {
    text: &'a str,
    starts: Vec<usize>,
    file: u32,
    /// The last position asked for: byte offset and its column.
    last: Cell<(usize, usize)>,
}

impl<'a> LineIndex<'a> {
    fn new(text: &'a str, file: u32) -> Self {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(i, _)| i + 1));
        Self {
            text,
            starts,
            file,
            last: Cell::new((0, 1)),
        }
    }

    fn loc(&self, offset: usize) -> Loc {
        let line = self.starts.partition_point(|s| *s <= offset).max(1);
        let start = self.starts.get(line - 1).copied().unwrap_or(0);
        let (last_offset, last_column) = self.last.get();
        let (from, column) = if (start..=offset).contains(&last_offset) {
            (last_offset, last_column)
        } else {
            (start, 1)
        };
        let column = self
            .text
            .get(from..offset)
            .map_or(1, |t| t.chars().count() + column);
        self.last.set((offset, column));
        Loc {
            file: self.file,
            line: line as u32,
            column: column as u32,
        }
    }
}

/// Deepest element nesting read (keeps the recursive builder and ticks within the stack).
pub(crate) const MAX_DEPTH: usize = 128;

fn convert(
    lines: &LineIndex<'_>,
    node: roxmltree::Node<'_, '_>,
    depth: usize,
    too_deep: &mut Option<Loc>,
) -> Element {
    // Positions in document order: the element, its attributes, its children.
    let loc = lines.loc(node.range().start);
    let attrs = node
        .attributes()
        .map(|a| {
            let name_loc = lines.loc(a.range_qname().start);
            Attr {
                name: a.name().to_string(),
                value: a.value().to_string(),
                loc: lines.loc(a.range_value().start),
                name_loc,
            }
        })
        .collect();
    let mut text = String::new();
    let mut children = Vec::new();
    for c in node.children() {
        if c.is_element() && depth >= MAX_DEPTH {
            too_deep.get_or_insert(lines.loc(c.range().start));
        } else if c.is_element() {
            children.push(convert(lines, c, depth + 1, too_deep));
        } else if c.is_text() {
            text.push_str(c.text().unwrap_or(""));
        }
    }
    Element {
        tag: node.tag_name().name().to_string(),
        attrs,
        children,
        text,
        loc,
    }
}
