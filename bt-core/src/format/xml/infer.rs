//! Nodes of the user's robot, inferred from a BT.CPP file: from its `<TreeNodesModel>` when
//! it has one (kinds, port directions and types), else from how the trees use them (the
//! explicit `<Action ID>` / `<Condition ID>` / `<Control ID>` / `<Decorator ID>` forms, the
//! number of children, the attributes). docs/interop.md, "Nodes of your own robot".

use super::read::{BUILT_IN, Ctx, Element, parse_dom};
use crate::error::{CoreError, Origin};
use crate::library::{Behavior, CustomSpec, NodeLibrary, ParamSpec, ParamType, PortDirection};
use crate::text::line_col;
use crate::tree::{CustomCategory, LeafKind};

/// What [`NodeLibrary::infer`] found: a library of the file's own nodes (every behaviour
/// marked `foreign`) and one warning for each inferred node.
#[derive(Debug, Clone, PartialEq)]
pub struct Inferred {
    /// The nodes the known library lacks; [`NodeLibrary::extended`] adds them to it.
    pub library: NodeLibrary,
    /// One line per inferred node: where it was first seen, what it was taken for and why.
    pub warnings: Vec<String>,
}

#[derive(Clone, Copy, PartialEq)]
enum Category {
    Leaf(LeafKind),
    Custom(CustomCategory),
}

struct Found {
    id: String,
    category: Category,
    ports: Vec<ParamSpec>,
    line: usize,
    why: String,
    description: String,
}

impl NodeLibrary {
    /// The nodes of a BT.CPP file that this library and BT.CPP's built-ins lack, as a
    /// library a user can save and edit (`convert --infer` writes it):
    ///
    /// ```
    /// # use bt_core::prelude::*;
    /// let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
    ///   <PipelineSequence><ComputePathToPose goal="{goal}" planner_id="GridBased"/>
    ///   <IsStuck/></PipelineSequence></BehaviorTree></root>"#;
    /// let found = NodeLibrary::study().infer(xml, &Origin::Code)?;
    /// let lib = found.library;
    /// assert_eq!(lib.get("ComputePathToPose").unwrap().params.len(), 2);
    /// assert_eq!(lib.get("IsStuck").unwrap().kind, LeafKind::Condition);
    /// assert!(lib.custom_node("PipelineSequence").is_some());
    /// assert_eq!(found.warnings.len(), 3);
    /// # Ok::<(), CoreError>(())
    /// ```
    pub fn infer(&self, xml: &str, origin: &Origin) -> Result<Inferred, CoreError> {
        let ctx = Ctx {
            text: xml,
            origin,
            library: self,
            warnings: Vec::new(),
            v3: true,
        };
        let root = parse_dom(&ctx)?;
        let mut found: Vec<Found> = Vec::new();
        for model in root.children.iter().filter(|c| c.name == "TreeNodesModel") {
            for el in &model.children {
                if let Some(f) = from_model(el, &ctx)?
                    && !self.knows(&f.id)
                    && !found.iter().any(|g| g.id == f.id)
                {
                    found.push(f);
                }
            }
        }
        let declared = found.len();
        for tree in root.children.iter().filter(|c| c.name == "BehaviorTree") {
            for n in &tree.children {
                walk(n, self, &ctx, declared, &mut found);
            }
        }
        let mut warnings = Vec::new();
        let mut behaviors = Vec::new();
        let mut custom = Vec::new();
        for f in found {
            let ports: Vec<&str> = f.ports.iter().map(|p| p.name.as_str()).collect();
            let what = match f.category {
                Category::Leaf(LeafKind::Action) => "an action",
                Category::Leaf(LeafKind::Condition) => "a condition",
                Category::Custom(CustomCategory::Control) => "a control",
                Category::Custom(CustomCategory::Decorator) => "a decorator",
            };
            warnings.push(format!(
                "line {}: <{}> is not in the node library: taken for {what} with {} ({})",
                f.line,
                f.id,
                match ports.is_empty() {
                    true => "no ports".to_string(),
                    false => format!("ports {}", ports.join(", ")),
                },
                f.why
            ));
            match f.category {
                Category::Leaf(kind) => behaviors.push(Behavior {
                    name: f.id.clone(),
                    model_id: f.id.clone(),
                    kind,
                    description: f.description,
                    params: f.ports,
                    template: f.id,
                    preconditions: Vec::new(),
                    postconditions: Vec::new(),
                    cost: 1.0,
                    foreign: true,
                }),
                Category::Custom(category) => custom.push(CustomSpec {
                    model_id: f.id,
                    category,
                    description: f.description,
                    ports: f.ports,
                }),
            }
        }
        let mut library = NodeLibrary::new(behaviors)?;
        library.custom = custom;
        Ok(Inferred { library, warnings })
    }

    /// Whether `model_id` is a behaviour, a custom node or a BT.CPP built-in.
    fn knows(&self, model_id: &str) -> bool {
        BUILT_IN.contains(&model_id)
            || self.by_model_id(model_id).is_some()
            || self.custom_node(model_id).is_some()
    }
}

/// A `<TreeNodesModel>` entry (`<Action ID="..."><input_port name=.../></Action>`).
fn from_model(el: &Element, ctx: &Ctx<'_>) -> Result<Option<Found>, CoreError> {
    let category = match el.name.as_str() {
        "Action" => Category::Leaf(LeafKind::Action),
        "Condition" => Category::Leaf(LeafKind::Condition),
        "Control" => Category::Custom(CustomCategory::Control),
        "Decorator" => Category::Custom(CustomCategory::Decorator),
        // SubTree models describe trees of the file, not nodes.
        _ => return Ok(None),
    };
    let id = el
        .attr("ID")
        .ok_or_else(|| ctx.err(el.pos, format!("<{}> without an ID attribute", el.name)))?;
    let mut ports = Vec::new();
    for p in &el.children {
        let direction = match p.name.as_str() {
            "input_port" => PortDirection::Input,
            "output_port" => PortDirection::Output,
            "inout_port" => PortDirection::InOut,
            other => {
                return Err(ctx.err(
                    p.pos,
                    format!("<{other}> in the model of {id}: expected a port"),
                ));
            }
        };
        let name = p
            .attr("name")
            .ok_or_else(|| ctx.err(p.pos, format!("a port of {id} without a name")))?;
        let ty = port_type(p.attr("type").unwrap_or(""), p.attr("default"));
        ports.push(ParamSpec {
            name: name.to_string(),
            description: p.text.trim().to_string(),
            ty,
            direction,
        });
    }
    Ok(Some(Found {
        id: id.to_string(),
        category,
        ports,
        line: line_col(ctx.text, el.pos).0,
        why: "declared in the file's <TreeNodesModel>".into(),
        description: el.attr("description").unwrap_or("").to_string(),
    }))
}

/// BT.CPP's port type name as a parameter type: integers, numbers and flags keep their
/// type; everything else (messages, poses, paths) is text.
fn port_type(name: &str, default: Option<&str>) -> ParamType {
    let base = name.trim().trim_start_matches("std::");
    let int = [
        "int", "unsigned", "long", "short", "int32_t", "int64_t", "uint32_t", "uint64_t",
        "uint16_t", "int16_t", "size_t",
    ];
    let default = default.map(str::trim);
    if int
        .iter()
        .any(|t| base == *t || base == format!("unsigned {t}"))
    {
        if let Some(d) = default.map_or(Some(0), |d| d.parse::<i64>().ok()) {
            return ParamType::Int {
                lower: i64::MIN,
                upper: i64::MAX,
                default: d,
            };
        }
    } else if matches!(base, "double" | "float") {
        if let Some(d) = default.map_or(Some(0.0), |d| {
            d.parse::<f64>().ok().filter(|x| x.is_finite())
        }) {
            return ParamType::Float {
                lower: -f64::MAX,
                upper: f64::MAX,
                step: 0.0,
                sigma: 0.0,
                default: d,
            };
        }
    } else if base == "bool"
        && let Some(d) = match default {
            None | Some("false" | "0") => Some(false),
            Some("true" | "1") => Some(true),
            _ => None,
        }
    {
        return ParamType::Bool { default: d };
    }
    ParamType::Text {
        default: default.unwrap_or("").to_string(),
    }
}

/// Records every unknown node under `e`; those declared by the model (the first
/// `declared` of `found`) keep their declaration, and gain only ports the trees use
/// beyond it.
fn walk(e: &Element, lib: &NodeLibrary, ctx: &Ctx<'_>, declared: usize, found: &mut Vec<Found>) {
    let explicit = matches!(
        e.name.as_str(),
        "Action" | "Condition" | "Control" | "Decorator"
    );
    let id = match explicit {
        true => e.attr("ID").unwrap_or("").to_string(),
        false => e.name.clone(),
    };
    if !id.is_empty() && !lib.knows(&id) && crate::text::is_valid_xml_name(&id) {
        let line = line_col(ctx.text, e.pos).0;
        let (category, why) = match (e.name.as_str(), e.children.len()) {
            ("Action", _) => (Category::Leaf(LeafKind::Action), "written <Action ID>"),
            ("Condition", _) => (
                Category::Leaf(LeafKind::Condition),
                "written <Condition ID>",
            ),
            ("Control", _) => (
                Category::Custom(CustomCategory::Control),
                "written <Control ID>",
            ),
            ("Decorator", _) => (
                Category::Custom(CustomCategory::Decorator),
                "written <Decorator ID>",
            ),
            (_, _) if NAV2_CONTROLS.contains(&id.as_str()) => (
                Category::Custom(CustomCategory::Control),
                "one of Nav2's controls",
            ),
            ("RateController", _) => (
                Category::Custom(CustomCategory::Decorator),
                "Nav2's rate decorator",
            ),
            (_, 0) if looks_like_condition(&id) => (
                Category::Leaf(LeafKind::Condition),
                "no children and a condition's name",
            ),
            (_, 0) => (Category::Leaf(LeafKind::Action), "no children"),
            (_, 1) => (Category::Custom(CustomCategory::Decorator), "one child"),
            _ => (
                Category::Custom(CustomCategory::Control),
                "several children",
            ),
        };
        let k = match found.iter().position(|f| f.id == id) {
            Some(k) => k,
            None => {
                found.push(Found {
                    id: id.clone(),
                    category,
                    ports: Vec::new(),
                    line,
                    why: format!("{why}, no <TreeNodesModel> entry"),
                    description: format!("Inferred from its use on line {line}."),
                });
                found.len() - 1
            }
        };
        let f = &mut found[k];
        // A decorator seen elsewhere with several children is a control.
        if k >= declared
            && f.category == Category::Custom(CustomCategory::Decorator)
            && e.children.len() > 1
        {
            f.category = Category::Custom(CustomCategory::Control);
        }
        for (name, value) in &e.attrs {
            let reserved = name == "name" || name.starts_with('_') || (explicit && name == "ID");
            if reserved || f.ports.iter().any(|p| &p.name == name) {
                continue;
            }
            let bound = value.trim_start().starts_with('{');
            f.ports.push(ParamSpec {
                name: name.clone(),
                description: String::new(),
                ty: ParamType::Text {
                    default: String::new(),
                },
                // Whether the node reads or writes a bound entry is not known from its use.
                direction: match bound {
                    true => PortDirection::InOut,
                    false => PortDirection::Input,
                },
            });
        }
    }
    for c in &e.children {
        walk(c, lib, ctx, declared, found);
    }
}

/// The Nav2 controls the executor ticks (tick/nav2.rs), controls even with one child.
const NAV2_CONTROLS: &[&str] = &["PipelineSequence", "RecoveryNode", "RoundRobin"];

/// Names people give conditions: `IsGoalReached`, `HasPath`, `BatteryOk`, `GoalUpdated`,
/// `CheckBattery`, `WouldAPlannerRecoveryHelp`, `DoorOpenCondition`.
fn looks_like_condition(id: &str) -> bool {
    let prefixed = ["Is", "Has", "Are", "Can", "Check", "Would", "Should"]
        .iter()
        .any(|p| {
            id.strip_prefix(p)
                .is_some_and(|r| r.starts_with(|c: char| c.is_ascii_uppercase()))
        });
    prefixed
        || ["Condition", "Ok", "Updated", "Reached"]
            .iter()
            .any(|s| id.ends_with(s))
}
