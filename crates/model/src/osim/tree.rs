//! Simbody's mobilizer order (`SimTKmath/src/MultibodyGraphMaker.cpp`,
//! `growTree`), which OpenSim uses through `Model::createMultibodyTree`.
//!
//! The tree grows from ground one level at a time; within a level, joints
//! are taken in JointSet order. A joint whose child is already in the tree
//! and whose parent is not becomes a reversed mobilizer. A massless body
//! reached by a moving joint is extended at once by its heaviest
//! unassigned neighbour, as Simbody does, so that no branch ends massless.
//! Joints that close a loop get no mobilizer (Simbody cuts them).

use crate::model::{JointIndex, Model};

/// Joints in mobilizer order; warns about bodies left out of the tree.
pub fn multibody_tree_order(model: &Model, warnings: &mut Vec<String>) -> Vec<JointIndex> {
    let nb = model.bodies.len();
    let mut level: Vec<Option<usize>> = vec![None; nb];
    level[0] = Some(0);
    let mut assigned = vec![false; model.joints.len()];
    let mut mob_level = vec![0usize; model.joints.len()];
    let mut order = Vec::with_capacity(model.joints.len());
    let ends = |j: usize| {
        (
            model.joints[j].parent_frame.body,
            model.joints[j].child_frame.body,
        )
    };
    let mobile = |j: usize| !model.joints[j].coordinates.is_empty();

    // Add joint j: its outboard body is the one not yet in the tree.
    let add = |j: usize,
               level: &mut Vec<Option<usize>>,
               assigned: &mut Vec<bool>,
               mob_level: &mut Vec<usize>,
               order: &mut Vec<JointIndex>|
     -> usize {
        let (p, c) = ends(j);
        let (inb, outb) = if level[p].is_some() { (p, c) } else { (c, p) };
        let l = level[inb].unwrap_or(0) + 1;
        level[outb] = Some(l);
        mob_level[j] = l;
        assigned[j] = true;
        order.push(j);
        outb
    };

    let mut added_here = vec![false; model.joints.len()];
    for lvl in 1.. {
        let mut any = false;
        for j in 0..model.joints.len() {
            if assigned[j] {
                if added_here[j] && mob_level[j] == lvl {
                    any = true;
                }
                continue;
            }
            let (p, c) = ends(j);
            let (pin, cin) = (level[p].is_some(), level[c].is_some());
            if pin == cin {
                continue;
            }
            let inb = if pin { p } else { c };
            if level[inb] != Some(lvl - 1) {
                continue;
            }
            let mut outb = add(j, &mut level, &mut assigned, &mut mob_level, &mut order);
            added_here[j] = true;
            any = true;
            if !mobile(j) || model.bodies[outb].mass > 0.0 {
                continue;
            }
            // Extend the massless branch to a massful body.
            loop {
                let heaviest = |forward: bool, level: &Vec<Option<usize>>, assigned: &Vec<bool>| {
                    let mut best: Option<(usize, f64)> = None;
                    for (k, &done) in assigned.iter().enumerate() {
                        let (kp, kc) = ends(k);
                        let (from, to) = if forward { (kp, kc) } else { (kc, kp) };
                        if done || from != outb || level[to].is_some() {
                            continue;
                        }
                        let m = model.bodies[to].mass;
                        if best.is_none_or(|(_, bm)| m > bm) {
                            best = Some((k, m));
                        }
                    }
                    best
                };
                let fwd = heaviest(true, &level, &assigned);
                let rev = heaviest(false, &level, &assigned);
                let pick = match (fwd, rev) {
                    (Some((k, m)), _) if m > 0.0 => Some((k, true)),
                    (_, Some((k, m))) if m > 0.0 => Some((k, true)),
                    (Some((k, _)), _) | (None, Some((k, _))) => Some((k, false)),
                    (None, None) => None,
                };
                let Some((k, done)) = pick else {
                    warnings.push(format!(
                        "body {} is massless and ends a branch of the tree",
                        model.bodies[outb].name
                    ));
                    break;
                };
                outb = add(k, &mut level, &mut assigned, &mut mob_level, &mut order);
                added_here[k] = true;
                if done {
                    break;
                }
            }
        }
        if !any {
            break;
        }
    }
    for (b, l) in level.iter().enumerate() {
        if l.is_none() {
            warnings.push(format!(
                "body {} is not connected to ground by joints (OpenSim would add a FreeJoint)",
                model.bodies[b].name
            ));
        }
    }
    for (j, a) in assigned.iter().enumerate() {
        if !a {
            warnings.push(format!(
                "joint {} closes a kinematic loop; Simbody replaces it by a loop constraint",
                model.joints[j].name
            ));
        }
    }
    order
}
