//! The benchmark tree: a Sequence of 100 Fallbacks, each with 8 failing and 1 succeeding
//! synchronous condition (1001 nodes; every tick ticks all of them).

use executive::{LeafContext, NodeModel, Registry};

pub fn registry() -> Registry {
    let mut r = Registry::with_builtins();
    r.register_sync(NodeModel::condition("Fails"), |_: &LeafContext| false)
        .expect("register Fails");
    r.register_sync(NodeModel::condition("Passes"), |_: &LeafContext| true)
        .expect("register Passes");
    r
}

pub fn xml() -> String {
    let mut x = String::from(
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"Bench\">\n  <BehaviorTree ID=\"Bench\">\n    <Sequence>\n",
    );
    for _ in 0..100 {
        x.push_str("      <Fallback>\n");
        for _ in 0..8 {
            x.push_str("        <Fails/>\n");
        }
        x.push_str("        <Passes/>\n      </Fallback>\n");
    }
    x.push_str("    </Sequence>\n  </BehaviorTree>\n</root>\n");
    x
}
