//! Where a tree comes from: a file or XML text (with the name its errors give it), and which
//! of its trees to run.

use std::path::PathBuf;

use crate::registry::{Registry, TreeOptions};
use crate::tree::Tree;
use crate::validate::{Diagnostic, LoadError, did_you_mean, nearest};
use crate::xml::document::{Loc, Project};

/// The XML of a tree: a file (with its includes) or text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TreeXml {
    /// A tree file; includes are relative to it.
    File(PathBuf),
    /// XML text; includes are relative to the working directory.
    Text {
        /// The text.
        xml: String,
        /// What errors call it (`name:line:column`).
        name: String,
    },
}

/// A tree to load: its XML and, optionally, the ID of the tree to run instead of the file's
/// `main_tree_to_execute`.
///
/// ```
/// use executive::{Registry, TreeOptions, TreeSource};
///
/// let xml = r#"<root BTCPP_format="4">
///   <BehaviorTree ID="Approach"><AlwaysSuccess/></BehaviorTree>
///   <BehaviorTree ID="Grasp"><AlwaysFailure/></BehaviorTree>
/// </root>"#;
/// let registry = Registry::with_builtins();
/// let source = TreeSource::text(xml, "two.xml").with_main_tree("Grasp");
/// let tree = registry.load_source(&source, &TreeOptions::default()).unwrap();
/// assert_eq!(tree.tree_id(), "Grasp");
/// let wrong = TreeSource::text(xml, "two.xml").with_main_tree("Pour");
/// let err = registry.load_source(&wrong, &TreeOptions::default()).unwrap_err();
/// assert_eq!(
///     err.to_string(),
///     "two.xml:1:1: the main tree `Pour` asked for is not a <BehaviorTree> of this file (its trees: Approach, Grasp)"
/// );
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TreeSource {
    /// The XML.
    pub xml: TreeXml,
    /// The tree to run, instead of `main_tree_to_execute`.
    pub main_tree: Option<String>,
}

impl TreeSource {
    /// A tree file.
    pub fn file(path: impl Into<PathBuf>) -> Self {
        Self {
            xml: TreeXml::File(path.into()),
            main_tree: None,
        }
    }

    /// XML text that errors call `name`.
    pub fn text(xml: impl Into<String>, name: impl Into<String>) -> Self {
        Self {
            xml: TreeXml::Text {
                xml: xml.into(),
                name: name.into(),
            },
            main_tree: None,
        }
    }

    /// The same XML, running the tree `id`.
    pub fn with_main_tree(mut self, id: impl Into<String>) -> Self {
        self.main_tree = Some(id.into());
        self
    }

    /// The file's path or the text's name.
    pub fn name(&self) -> String {
        match &self.xml {
            TreeXml::File(path) => path.display().to_string(),
            TreeXml::Text { name, .. } => name.clone(),
        }
    }

    fn project(&self) -> Result<Project, LoadError> {
        let mut project = match &self.xml {
            TreeXml::File(path) => Project::from_file(path),
            TreeXml::Text { xml, name } => Project::from_str(xml, name),
        };
        let Some(id) = &self.main_tree else {
            return Ok(project);
        };
        let top = Loc {
            file: 0,
            line: 1,
            column: 1,
        };
        if project.trees.iter().any(|t| &t.id == id) {
            project.main = Some((id.clone(), top));
        } else if project.diagnostics.is_empty() {
            let ids: Vec<&str> = project.trees.iter().map(|t| t.id.as_str()).collect();
            let hint = did_you_mean(&nearest(id, ids.iter().copied()));
            return Err(LoadError {
                diagnostics: vec![Diagnostic {
                    file: self.name(),
                    line: top.line,
                    column: top.column,
                    message: format!(
                        "the main tree `{id}` asked for is not a <BehaviorTree> of this file{hint} (its trees: {})",
                        if ids.is_empty() {
                            "none".to_string()
                        } else {
                            ids.join(", ")
                        }
                    ),
                    unknown_node: None,
                }],
            });
        }
        Ok(project)
    }
}

impl Registry {
    /// Loads, validates and builds the tree `source` names, as
    /// [`Registry::load_file`] and [`Registry::load_str`] do.
    ///
    /// # Errors
    /// Every problem, with file:line:column; a `main_tree` the file does not define.
    pub fn load_source(
        &self,
        source: &TreeSource,
        options: &TreeOptions,
    ) -> Result<Tree, LoadError> {
        crate::xml::build::build(self, source.project()?, options)
    }
}
