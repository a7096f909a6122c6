//! The link tree: checks that the joints form one tree, and the world pose of every link and joint
//! from the joint origins (joint motion ignored: every joint at zero).

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Vector3};

use super::error::UrdfError;
use super::shape::origin;
use super::xml::Doc;

/// The tree with world poses.
#[derive(Debug, Clone)]
pub(crate) struct Tree {
    /// World pose of each link, by index into `robot.links`.
    pub link_pose: Vec<Isometry3<f64>>,
    /// World pose of each joint frame, by index into `robot.joints`.
    pub joint_pose: Vec<Isometry3<f64>>,
    /// Parent link index of each joint.
    pub joint_parent: Vec<usize>,
    /// Child link index of each joint.
    pub joint_child: Vec<usize>,
    /// Joints leaving each link.
    pub children: Vec<Vec<usize>>,
}

impl Tree {
    /// Build the tree of a parsed robot, or say why the links do not form one.
    pub fn build(robot: &urdf_rs::Robot, file: &Path, doc: &Doc) -> Result<Tree, UrdfError> {
        let file = file.to_path_buf();
        if robot.links.is_empty() {
            return Err(UrdfError::NoLinks {
                file,
                robot: robot.name.clone(),
            });
        }
        let mut index: HashMap<&str, usize> = HashMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if index.insert(l.name.as_str(), i).is_some() {
                return Err(UrdfError::DuplicateLink {
                    file,
                    link: l.name.clone(),
                });
            }
        }
        let n = robot.links.len();
        let mut joint_parent = Vec::with_capacity(robot.joints.len());
        let mut joint_child = Vec::with_capacity(robot.joints.len());
        let mut parent_joints: Vec<Vec<usize>> = vec![Vec::new(); n];
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (j, joint) in robot.joints.iter().enumerate() {
            let find = |role: &str, link: &str| {
                index.get(link).copied().ok_or_else(|| UrdfError::MissingLink {
                    file: file.clone(),
                    joint: joint.name.clone(),
                    role: role.to_string(),
                    link: link.to_string(),
                    line: doc.line_of(|e| e.name == "joint" && e.attr("name") == Some(joint.name.as_str())),
                })
            };
            let p = find("parent", &joint.parent.link)?;
            let c = find("child", &joint.child.link)?;
            joint_parent.push(p);
            joint_child.push(c);
            parent_joints[c].push(j);
            children[p].push(j);
        }
        for (c, js) in parent_joints.iter().enumerate() {
            if js.len() > 1 {
                return Err(UrdfError::SeveralParents {
                    file,
                    link: robot.links[c].name.clone(),
                    joints: js.iter().map(|&j| robot.joints[j].name.clone()).collect(),
                });
            }
        }
        let roots: Vec<usize> = (0..n).filter(|&i| parent_joints[i].is_empty()).collect();
        if roots.len() > 1 {
            return Err(UrdfError::SeveralRoots {
                file,
                roots: roots.iter().map(|&i| robot.links[i].name.clone()).collect(),
            });
        }
        let mut link_pose: Vec<Option<Isometry3<f64>>> = vec![None; n];
        let mut joint_pose = vec![Isometry3::identity(); robot.joints.len()];
        let mut queue: Vec<usize> = roots.clone();
        if let Some(&r) = roots.first() {
            link_pose[r] = Some(Isometry3::identity());
        }
        while let Some(l) = queue.pop() {
            let here = link_pose[l].unwrap_or_else(Isometry3::identity);
            for &j in &children[l] {
                let o = &robot.joints[j].origin;
                let pose = here * origin(o.xyz.0, o.rpy.0);
                let finite = pose.translation.vector.iter().all(|v| v.is_finite())
                    && pose.rotation.coords.iter().all(|v| v.is_finite());
                if !finite {
                    return Err(UrdfError::Invalid {
                        file,
                        element: format!("joint `{}` > <origin>", robot.joints[j].name),
                        message: "xyz and rpy must be finite numbers".into(),
                    });
                }
                joint_pose[j] = pose;
                let c = joint_child[j];
                if link_pose[c].is_none() {
                    link_pose[c] = Some(pose);
                    queue.push(c);
                }
            }
        }
        let unreached: Vec<String> = (0..n)
            .filter(|&i| link_pose[i].is_none())
            .map(|i| robot.links[i].name.clone())
            .collect();
        if !unreached.is_empty() {
            return Err(UrdfError::Loop { file, links: unreached });
        }
        Ok(Tree {
            link_pose: link_pose
                .into_iter()
                .map(|p| p.unwrap_or_else(Isometry3::identity))
                .collect(),
            joint_pose,
            joint_parent,
            joint_child,
            children,
        })
    }

    /// The joint's axis in the world, normalised; `None` for a zero or non-finite axis.
    pub fn joint_axis(&self, robot: &urdf_rs::Robot, j: usize) -> Option<Vector3<f64>> {
        let a = robot.joints[j].axis.xyz.0;
        let v = self.joint_pose[j].rotation * Vector3::new(a[0], a[1], a[2]);
        let n = v.norm();
        (n.is_finite() && n > 1e-9).then(|| v / n)
    }

    /// The links of the subtree below (and including) a link.
    pub fn subtree(&self, link: usize) -> Vec<usize> {
        let mut out = vec![link];
        let mut k = 0;
        while k < out.len() {
            for &j in &self.children[out[k]] {
                let c = self.joint_child[j];
                if !out.contains(&c) {
                    out.push(c);
                }
            }
            k += 1;
        }
        out
    }
}
