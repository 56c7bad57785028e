//! Auto-complete: what a proposed tree must keep of the user's to count
//! as additions to it.

use bt_core::prelude::*;

/// An addition to the user's tree proposed by [`crate::Session::complete`].
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Completion {
    /// The user's tree with the additions.
    pub tree: BehaviorTree,
    /// The same in the string form.
    pub text: String,
    /// Who proposed it: `llm` (the language model) or `planner` (offline).
    pub method: String,
    /// What was added: the conditions the planner expanded, or the model's new leaves
    /// (string form).
    pub expanded: Vec<String>,
}

fn leaves(tree: &BehaviorTree) -> Vec<&Leaf> {
    tree.root()
        .preorder()
        .into_iter()
        .filter_map(Node::as_leaf)
        .collect()
}

/// `proposal` as an addition to `user`: every leaf of the user's tree in it, in the same
/// order; each locked node of the user's found unchanged and locked again; something added,
/// and (with `skills`) only enabled behaviours added. Returns the tree with the locks and the
/// added leaves (string form), or why it is refused.
pub(crate) fn as_addition(
    user: &BehaviorTree,
    mut proposal: BehaviorTree,
    library: &NodeLibrary,
    skills: Option<&NodeLibrary>,
) -> Result<(BehaviorTree, Vec<String>), String> {
    let words = |l: &Leaf| bt_core::format::string::leaf_to_string(l, library);
    let theirs = leaves(user);
    let mut added = Vec::new();
    {
        let mut wanted = theirs.iter().peekable();
        for leaf in leaves(&proposal) {
            if wanted.peek().is_some_and(|w| **w == leaf) {
                wanted.next();
                continue;
            }
            if let Some(s) = skills
                && s.get(&leaf.behavior).is_none()
            {
                return Err(format!(
                    "adds {}, which is not an enabled skill",
                    words(leaf)
                ));
            }
            added.push(words(leaf));
        }
        if let Some(missing) = wanted.next() {
            return Err(format!("drops or reorders {} of the tree", words(missing)));
        }
    }
    if added.is_empty() {
        return Err("adds nothing".into());
    }
    for id in user.locked_nodes() {
        let Some(locked) = user.find(id) else {
            continue;
        };
        let same = proposal
            .root()
            .preorder()
            .into_iter()
            .find(|n| !n.is_locked() && n.same_content(locked))
            .map(Node::id);
        match same {
            Some(at) => proposal.set_locked(at, true).map_err(|e| e.to_string())?,
            None => return Err(format!("changes locked node {id} ({})", locked.label())),
        }
    }
    bt_core::validate::validate(&proposal, library).map_err(|e| e.to_string())?;
    Ok((proposal, added))
}
