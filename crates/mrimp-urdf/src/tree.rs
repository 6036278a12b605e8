//! The link/joint topology of a URDF: name checks, the single root, cycles, and the tree order.

use std::collections::HashMap;

use crate::error::ErrorKind;

/// The checked topology: every link has at most one parent joint, there is one root and no
/// cycle, and `order` lists every joint (fixed ones too) depth first from the root, the children
/// of a link in the order their joints appear in the file.
#[derive(Debug)]
pub(crate) struct Tree {
    /// Index of the root link.
    pub root: usize,
    /// `(parent link, child link)` of each joint, indices into the URDF's links.
    pub ends: Vec<(usize, usize)>,
    /// Joint indices in tree order (depth first, pre-order).
    pub order: Vec<usize>,
}

impl Tree {
    /// `links[i]` = name of link i; `joints[j]` = (name, parent link name, child link name).
    pub fn new(links: &[&str], joints: &[(&str, &str, &str)]) -> Result<Self, ErrorKind> {
        if links.is_empty() {
            return Err(ErrorKind::NoLinks);
        }
        let mut index: HashMap<&str, usize> = HashMap::with_capacity(links.len());
        for (i, name) in links.iter().enumerate() {
            if index.insert(name, i).is_some() {
                return Err(ErrorKind::DuplicateLink {
                    link: (*name).to_owned(),
                });
            }
        }
        let mut joint_names: HashMap<&str, usize> = HashMap::with_capacity(joints.len());
        let mut ends = Vec::with_capacity(joints.len());
        let mut parent_joint: Vec<Option<usize>> = vec![None; links.len()];
        for (j, (name, parent, child)) in joints.iter().enumerate() {
            if joint_names.insert(name, j).is_some() {
                return Err(ErrorKind::DuplicateJoint {
                    joint: (*name).to_owned(),
                });
            }
            let find = |link: &str, role| {
                index
                    .get(link)
                    .copied()
                    .ok_or_else(|| ErrorKind::UnknownLink {
                        joint: (*name).to_owned(),
                        role,
                        link: link.to_owned(),
                    })
            };
            let p = find(parent, "parent")?;
            let c = find(child, "child")?;
            if let Some(first) = parent_joint[c] {
                return Err(ErrorKind::TwoParents {
                    link: (*child).to_owned(),
                    first: joints[first].0.to_owned(),
                    second: (*name).to_owned(),
                });
            }
            parent_joint[c] = Some(j);
            ends.push((p, c));
        }

        if let Some(cycle) = find_cycle(&parent_joint, &ends) {
            return Err(ErrorKind::Cycle {
                links: cycle.iter().map(|&j| links[ends[j].0].to_owned()).collect(),
                joints: cycle.iter().map(|&j| joints[j].0.to_owned()).collect(),
            });
        }

        // Without cycles, following parents from any link ends at a root, so there is one.
        let roots: Vec<usize> = (0..links.len())
            .filter(|&l| parent_joint[l].is_none())
            .collect();
        let root = match roots.as_slice() {
            [r] => *r,
            _ => {
                return Err(ErrorKind::SeveralRoots {
                    roots: roots.iter().map(|&r| links[r].to_owned()).collect(),
                })
            }
        };

        let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
        for (j, &(p, _)) in ends.iter().enumerate() {
            children[p].push(j);
        }
        let mut order = Vec::with_capacity(joints.len());
        let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
        while let Some(j) = stack.pop() {
            order.push(j);
            stack.extend(children[ends[j].1].iter().rev());
        }
        Ok(Tree { root, ends, order })
    }
}

/// Returns the joints of one cycle, each joint's child being the next one's parent.
fn find_cycle(parent_joint: &[Option<usize>], ends: &[(usize, usize)]) -> Option<Vec<usize>> {
    // 0 = unvisited, 1 = on the current upward walk, 2 = known to reach a root.
    let mut state = vec![0u8; parent_joint.len()];
    for start in 0..parent_joint.len() {
        let mut walk = Vec::new();
        let mut link = start;
        loop {
            match state[link] {
                2 => break,
                1 => {
                    // `link` is on this walk: the cycle is the part of the walk from it.
                    let from = walk.iter().position(|&l| l == link).unwrap_or(0);
                    let mut joints: Vec<usize> = walk[from..]
                        .iter()
                        .filter_map(|&l| parent_joint[l])
                        .collect();
                    // The walk goes child → parent; report parent → child.
                    joints.reverse();
                    return Some(joints);
                }
                _ => {}
            }
            state[link] = 1;
            walk.push(link);
            match parent_joint[link] {
                Some(j) => link = ends[j].0,
                None => break,
            }
        }
        for l in walk {
            state[l] = 2;
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn order_is_depth_first_with_children_in_file_order() {
        // base ─ a ─ a2, base ─ b; the file lists a2's joint first and b's before a's.
        let links = ["base", "a", "a2", "b"];
        let joints = [("ja2", "a", "a2"), ("jb", "base", "b"), ("ja", "base", "a")];
        let tree = Tree::new(&links, &joints).map_err(|e| e.to_string());
        let tree = tree.as_ref().map(|t| (t.root, t.order.clone()));
        assert_eq!(tree, Ok((0, vec![1, 2, 0])));
    }

    #[test]
    fn cycle_is_reported_in_parent_to_child_order() {
        let links = ["base", "a", "b", "c"];
        let joints = [("j0", "base", "a"), ("j1", "b", "c"), ("j2", "c", "b")];
        let msg = Tree::new(&links, &joints)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default();
        assert!(
            msg.contains("link 'b' -> joint 'j1' -> link 'c' -> joint 'j2' -> link 'b'")
                || msg.contains("link 'c' -> joint 'j2' -> link 'b' -> joint 'j1' -> link 'c'"),
            "{msg}"
        );
    }
}
