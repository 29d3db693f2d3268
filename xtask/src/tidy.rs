//! The crate dependency rules of ARCHITECTURE.md, checked over `cargo metadata`.
//!
//! 1. Only `nuno-gpu` (and what sits on top of it) may pull in wgpu, directly or not;
//!    only `nuno-eval` the peer solver (`rapier-cloth-core`), the reference it measures
//!    nuno against, never something nuno is built on.
//! 2. Each library crate may use only the workspace crates listed for it below: data
//!    flows one way (body → proximity → coarse → refine → wrinkle → gpu), and sibling
//!    stage crates do not depend on each other sideways.
//! 3. `nuno-testkit` is a dev-dependency only.

use std::collections::{BTreeMap, BTreeSet};

use anyhow::{Context, bail};
use serde_json::Value;

/// Workspace crates each crate may depend on (normal dependencies).
const ALLOWED: &[(&str, &[&str])] = &[
    ("nuno-mesh", &[]),
    ("nuno-testkit", &[]),
    ("nuno-shaders", &[]),
    ("nuno-coarse", &["nuno-mesh"]),
    ("nuno-body", &["nuno-mesh"]),
    ("nuno-proximity", &["nuno-mesh"]),
    ("nuno-refine", &["nuno-mesh"]),
    ("nuno-wrinkle", &["nuno-mesh", "nuno-refine"]),
    ("nuno-gpu", &["nuno-shaders", "nuno-mesh", "nuno-refine", "nuno-wrinkle"]),
    (
        "nuno",
        &["nuno-mesh", "nuno-coarse", "nuno-body", "nuno-proximity", "nuno-refine", "nuno-wrinkle", "nuno-shaders"],
    ),
    ("nuno-eval", &["nuno", "nuno-mesh", "nuno-coarse", "nuno-body", "nuno-proximity", "nuno-refine", "nuno-wrinkle"]),
    ("nuno-cli", &["nuno", "nuno-gpu", "nuno-shaders"]),
    ("xtask", &[]),
];

/// Packages only some workspace crates may reach (directly or not), and those crates.
const FENCED: &[(&str, &[&str])] = &[("wgpu", &["nuno-gpu", "nuno-cli"]), ("rapier-cloth-core", &["nuno-eval"])];

pub(crate) fn check() -> anyhow::Result<()> {
    let out = super::cargo()
        .args(["metadata", "--format-version", "1", "--locked"])
        .output()
        .context("running cargo metadata")?;
    if !out.status.success() {
        bail!("cargo metadata failed: {}", String::from_utf8_lossy(&out.stderr));
    }
    let meta: Value = serde_json::from_slice(&out.stdout).context("parsing cargo metadata")?;
    let problems = violations(&meta)?;
    if problems.is_empty() {
        eprintln!("tidy: dependency rules hold");
        Ok(())
    } else {
        for p in &problems {
            eprintln!("tidy: {p}");
        }
        bail!("{} dependency rule violation(s)", problems.len())
    }
}

fn str_of<'a>(v: &'a Value, key: &str) -> &'a str {
    v.get(key).and_then(Value::as_str).unwrap_or_default()
}

pub(crate) fn violations(meta: &Value) -> anyhow::Result<Vec<String>> {
    let empty = Vec::new();
    let packages = meta.get("packages").and_then(Value::as_array).unwrap_or(&empty);
    let members: BTreeSet<&str> = meta
        .get("workspace_members")
        .and_then(Value::as_array)
        .unwrap_or(&empty)
        .iter()
        .filter_map(Value::as_str)
        .collect();
    let name_of: BTreeMap<&str, &str> = packages.iter().map(|p| (str_of(p, "id"), str_of(p, "name"))).collect();
    let ws_names: BTreeSet<&str> = members.iter().filter_map(|id| name_of.get(id).copied()).collect();
    let allowed: BTreeMap<&str, &[&str]> = ALLOWED.iter().copied().collect();
    let mut problems = Vec::new();

    // Rules 2 and 3 from each member's manifest.
    for p in packages.iter().filter(|p| members.contains(str_of(p, "id"))) {
        let name = str_of(p, "name");
        let Some(ok) = allowed.get(name) else {
            problems.push(format!(
                "{name} has no entry in xtask/src/tidy.rs ALLOWED; add one and a paragraph in ARCHITECTURE.md"
            ));
            continue;
        };
        for d in p.get("dependencies").and_then(Value::as_array).unwrap_or(&empty) {
            let dep = str_of(d, "name");
            let kind = d.get("kind").and_then(Value::as_str);
            if !ws_names.contains(dep) {
                continue;
            }
            let dev = kind == Some("dev");
            if dep == "nuno-testkit" && !dev {
                problems.push(format!("{name} depends on nuno-testkit outside [dev-dependencies]"));
            } else if !dev && !ok.contains(&dep) {
                problems.push(format!("{name} must not depend on {dep} (allowed: {ok:?})"));
            }
        }
    }

    // Rule 1 over the resolved graph (normal and build dependencies).
    let resolve = meta.get("resolve").context("cargo metadata has no resolve graph")?;
    let nodes = resolve.get("nodes").and_then(Value::as_array).unwrap_or(&empty);
    let deps_of: BTreeMap<&str, Vec<&str>> = nodes
        .iter()
        .map(|n| {
            let deps = n
                .get("deps")
                .and_then(Value::as_array)
                .unwrap_or(&empty)
                .iter()
                .filter(|d| {
                    d.get("dep_kinds")
                        .and_then(Value::as_array)
                        .is_some_and(|ks| ks.iter().any(|k| k.get("kind").and_then(Value::as_str) != Some("dev")))
                })
                .map(|d| str_of(d, "pkg"))
                .collect();
            (str_of(n, "id"), deps)
        })
        .collect();
    for &id in &members {
        let name = name_of.get(id).copied().unwrap_or_default();
        let mut seen = BTreeSet::new();
        let mut stack = vec![id];
        while let Some(n) = stack.pop() {
            if !seen.insert(n) {
                continue;
            }
            let reached = name_of.get(n).copied().unwrap_or_default();
            if let Some((fenced, ok)) = FENCED.iter().find(|(f, _)| *f == reached)
                && !ok.contains(&name)
            {
                problems.push(format!("{name} pulls in {fenced}; only {ok:?} may"));
            }
            stack.extend(deps_of.get(n).into_iter().flatten());
        }
    }
    Ok(problems)
}

#[cfg(test)]
mod tests {
    use serde_json::json;

    #[test]
    fn sideways_gpu_and_peer_dependencies_are_caught() {
        let meta = json!({
            "workspace_members": ["a", "b", "c", "e"],
            "packages": [
                {"id": "a", "name": "nuno-coarse", "dependencies": [{"name": "nuno-proximity", "kind": null}]},
                {"id": "b", "name": "nuno-proximity", "dependencies": [{"name": "nuno-testkit", "kind": null}]},
                {"id": "c", "name": "nuno-testkit", "dependencies": []},
                {"id": "w", "name": "wgpu", "dependencies": []},
                {"id": "e", "name": "nuno-eval", "dependencies": []},
                {"id": "r", "name": "rapier-cloth-core", "dependencies": []}
            ],
            "resolve": {"nodes": [
                {"id": "a", "deps": [{"pkg": "b", "dep_kinds": [{"kind": null}]}]},
                {"id": "b", "deps": [{"pkg": "w", "dep_kinds": [{"kind": null}]}]},
                {"id": "c", "deps": [{"pkg": "r", "dep_kinds": [{"kind": null}]}]},
                {"id": "w", "deps": []},
                {"id": "e", "deps": [{"pkg": "r", "dep_kinds": [{"kind": null}]}]},
                {"id": "r", "deps": []}
            ]}
        });
        let p = super::violations(&meta).expect("well-formed");
        assert!(p.iter().any(|m| m.contains("nuno-coarse must not depend on nuno-proximity")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("outside [dev-dependencies]")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("nuno-coarse pulls in wgpu")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("nuno-proximity pulls in wgpu")), "{p:?}");
        assert!(p.iter().any(|m| m.contains("nuno-testkit pulls in rapier-cloth-core")), "{p:?}");
        assert!(!p.iter().any(|m| m.contains("nuno-eval pulls in")), "{p:?}");
    }
}
