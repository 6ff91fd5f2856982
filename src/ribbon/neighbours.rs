//! Neighbouring ribbons of one surface must agree in polarity.
//!
//! Each ribbon is built from its own trace and stations, so nothing ties the way-up of
//! one ribbon to the next: two traces of the same horizon (the contact on either side
//! of a valley, say) can end up facing opposite ways when a station's overturned mark
//! is missing on one of them. Besides a ribbon flipping along its own length (see
//! [`extension_directions`](super::extension_directions)) this is the second way
//! polarity goes wrong.
//!
//! [`compare_neighbours`] finds, for every two ribbons of the same surface that come
//! within a distance of each other, their closest approach and whether their way-up
//! normals there point the same way; [`align_neighbours`] decides which ribbons to flip
//! so that each agrees with its neighbours, and [`Ribbon::flip_polarity`] flips one.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use glam::DVec3;
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{Envelope, ParentNode, RTree, RTreeNode, RTreeObject, AABB};

use super::solid::used_vertices;
use super::{Ribbon, RibbonError};

/// Options of [`compare_neighbours`].
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct NeighbourOptions {
    /// Two ribbons are neighbours where a vertex of one comes within this distance of a
    /// vertex of the other, metres (3D distance; default 200 m).
    pub distance: f64,
}

impl Default for NeighbourOptions {
    fn default() -> Self {
        Self { distance: 200.0 }
    }
}

impl NeighbourOptions {
    /// Set the neighbour distance in metres.
    pub fn with_distance(mut self, distance: f64) -> Self {
        self.distance = distance;
        self
    }
}

/// Two neighbouring ribbons at their closest approach.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NeighbourPair {
    /// Index of the first ribbon (the smaller index).
    pub a: usize,
    /// Index of the second ribbon (`b > a`).
    pub b: usize,
    /// True when the way-up normals at the two closest vertices point the same way
    /// (their dot product is positive).
    pub agree: bool,
    /// The midpoint of the two closest vertices, metres.
    pub at: DVec3,
    /// The distance between the two closest vertices, metres.
    pub distance: f64,
    /// The angle between the two way-up normals there, degrees in `[0, 180]` (above 90
    /// when they disagree).
    pub angle_deg: f64,
}

type Vertex = GeomWithData<[f64; 3], usize>;

/// One ribbon's vertices, indexed.
struct Indexed {
    tree: RTree<Vertex>,
    lo: [f64; 3],
    hi: [f64; 3],
}

fn arr(p: DVec3) -> [f64; 3] {
    [p.x, p.y, p.z]
}

fn index_ribbon(i: usize, ribbon: &Ribbon) -> Result<Option<Indexed>, RibbonError> {
    let used = used_vertices(ribbon).map_err(|f| RibbonError::InvalidTriangle {
        triangle: f.triangle,
        reason: format!("{} (ribbon {i})", f.reason),
    })?;
    let vertices: Vec<Vertex> = used
        .iter()
        .enumerate()
        .filter(|&(v, &u)| u && ribbon.points[v].is_finite())
        .map(|(v, _)| GeomWithData::new(arr(ribbon.points[v]), v))
        .collect();
    let Some(first) = vertices.first() else {
        return Ok(None);
    };
    let (mut lo, mut hi) = (*first.geom(), *first.geom());
    for v in &vertices {
        for k in 0..3 {
            lo[k] = lo[k].min(v.geom()[k]);
            hi[k] = hi[k].max(v.geom()[k]);
        }
    }
    Ok(Some(Indexed {
        tree: RTree::bulk_load(vertices),
        lo,
        hi,
    }))
}

/// The way-up normal at vertex `v` of `ribbon` (its column's), checked by
/// [`used_vertices`].
fn normal_at(ribbon: &Ribbon, v: usize) -> DVec3 {
    ribbon.orientations[v / ribbon.rows].normal()
}

/// The two nearest vertices of two ribbons.
struct Closest {
    distance_2: f64,
    a: usize,
    b: usize,
}

/// A node of a vertex tree: a subtree or one vertex.
#[derive(Clone, Copy)]
enum Node<'t> {
    Parent(&'t ParentNode<Vertex>),
    Leaf(&'t Vertex),
}

impl<'t> Node<'t> {
    fn of(n: &'t RTreeNode<Vertex>) -> Self {
        match n {
            RTreeNode::Parent(p) => Node::Parent(p),
            RTreeNode::Leaf(v) => Node::Leaf(v),
        }
    }
    fn envelope(self) -> AABB<[f64; 3]> {
        match self {
            Node::Parent(p) => p.envelope(),
            Node::Leaf(v) => v.envelope(),
        }
    }
}

/// Squared distance between two boxes (0 where they overlap).
fn box_distance_2(a: &AABB<[f64; 3]>, b: &AABB<[f64; 3]>) -> f64 {
    let (al, au, bl, bu) = (a.lower(), a.upper(), b.lower(), b.upper());
    (0..3)
        .map(|k| (bl[k] - au[k]).max(al[k] - bu[k]).max(0.0).powi(2))
        .sum()
}

/// The nearest pair of vertices, one from each tree, if any are within `sqrt(max_2)`:
/// a branch-and-bound walk down both trees at once, nearest node pairs first, that
/// drops every pair of subtrees farther apart than the best distance so far. Among
/// equally near pairs the first found is kept.
fn closest_pair(a: &RTree<Vertex>, b: &RTree<Vertex>, max_2: f64) -> Option<Closest> {
    let mut best: Option<Closest> = None;
    let mut stack = vec![(Node::Parent(a.root()), Node::Parent(b.root()))];
    let mut children = Vec::new();
    while let Some((na, nb)) = stack.pop() {
        let bound = best.as_ref().map_or(max_2, |c| c.distance_2);
        if box_distance_2(&na.envelope(), &nb.envelope()) > bound {
            continue;
        }
        children.clear();
        match (na, nb) {
            (Node::Leaf(va), Node::Leaf(vb)) => {
                let d2 = box_distance_2(&va.envelope(), &vb.envelope());
                if d2 <= max_2 && best.as_ref().is_none_or(|c| d2 < c.distance_2) {
                    best = Some(Closest {
                        distance_2: d2,
                        a: va.data,
                        b: vb.data,
                    });
                }
                continue;
            }
            // Split the parent, or of two parents the one with the larger box.
            (Node::Parent(pa), Node::Parent(pb))
                if pa.envelope().area() >= pb.envelope().area() =>
            {
                children.extend(pa.children().iter().map(|c| (Node::of(c), nb)));
            }
            (Node::Parent(pa), Node::Leaf(_)) => {
                children.extend(pa.children().iter().map(|c| (Node::of(c), nb)));
            }
            (_, Node::Parent(pb)) => {
                children.extend(pb.children().iter().map(|c| (na, Node::of(c))));
            }
        }
        let mut keyed: Vec<(f64, (Node, Node))> = children
            .iter()
            .map(|&(x, y)| (box_distance_2(&x.envelope(), &y.envelope()), (x, y)))
            .filter(|(d2, _)| *d2 <= bound)
            .collect();
        // Farthest pushed first, so the nearest is walked first.
        keyed.sort_by(|x, y| y.0.total_cmp(&x.0));
        stack.extend(keyed.into_iter().map(|(_, pair)| pair));
    }
    best
}

/// Compare the polarity of neighbouring ribbons of the same surface.
///
/// Each ribbon is built from its own trace and stations, so nothing ties the way-up of
/// one to the next: two traces of one horizon (the contact on either side of a valley,
/// say) face opposite ways when an overturned mark is missing on one of them. This
/// finds where that happens; [`align_neighbours`] decides which ribbons to flip and
/// [`Ribbon::flip_polarity`] flips them.
///
/// `groups[i]` names the surface ribbon `i` belongs to (traces sharing a horizon
/// field value, say); only ribbons of the same group are compared, and a ribbon is not
/// its own neighbour. Two ribbons are neighbours when a used vertex of one (a vertex of
/// one of its triangles; non-finite ones are ignored) comes within `opts.distance` of a
/// used vertex of the other. For each such pair one [`NeighbourPair`] is returned, at
/// their closest approach (the two vertices nearest each other; among equally near
/// ones, the first found), sorted by `(a, b)`. Whether they agree is judged by the
/// way-up normals of the two vertices' columns.
///
/// An R-tree of the ribbons' bounding boxes finds the candidate pairs (boxes within the
/// distance of each other), and a walk down both ribbons' vertex R-trees at once finds
/// their closest approach, dropping every pair of subtrees farther apart than the best
/// so far. Indexing costs `O(n log n)` for a ribbon of `n` vertices; a candidate pair
/// whose vertices never come within the distance is usually dismissed near the roots.
///
/// Errors: [`RibbonError::GroupsMismatch`] unless there is one group per ribbon;
/// [`RibbonError::InvalidOption`] for a distance that is negative or not finite;
/// [`RibbonError::InvalidTriangle`] for a triangle naming a vertex a ribbon does not
/// have.
///
/// ```
/// use georibbon::orient::Orientation;
/// use georibbon::ribbon::{build_ribbon, compare_neighbours, NeighbourOptions, RibbonOptions};
/// use glam::DVec3;
/// let o = Orientation::from_dip_direction_deg(30.0, 90.0)?;
/// let line = |y0: f64| -> Vec<DVec3> { (0..4).map(|i| DVec3::new(0.0, y0 + 50.0 * i as f64, 0.0)).collect() };
/// let a = build_ribbon(&line(0.0), &[o; 4], &RibbonOptions::default())?;
/// // The same bed further along strike, but with its polarity reversed.
/// let b = build_ribbon(&line(250.0), &[o.reversed(); 4], &RibbonOptions::default())?;
/// let pairs = compare_neighbours(&[&a, &b], &[7, 7], &NeighbourOptions::default())?;
/// assert_eq!(pairs.len(), 1);
/// assert!(!pairs[0].agree);
/// assert!((pairs[0].distance - 100.0).abs() < 1e-9); // from y = 150 to y = 250
/// # Ok::<_, georibbon::Error>(())
/// ```
pub fn compare_neighbours(
    ribbons: &[&Ribbon],
    groups: &[usize],
    opts: &NeighbourOptions,
) -> Result<Vec<NeighbourPair>, RibbonError> {
    if groups.len() != ribbons.len() {
        return Err(RibbonError::GroupsMismatch {
            ribbons: ribbons.len(),
            groups: groups.len(),
        });
    }
    let d = opts.distance;
    if !d.is_finite() || d < 0.0 {
        return Err(RibbonError::InvalidOption {
            option: "distance",
            value: d.to_string(),
            reason: "must be a finite distance >= 0 metres",
        });
    }
    let indexed: Vec<Option<Indexed>> = ribbons
        .iter()
        .enumerate()
        .map(|(i, r)| index_ribbon(i, r))
        .collect::<Result<_, _>>()?;
    let boxes: RTree<GeomWithData<Rectangle<[f64; 3]>, usize>> = RTree::bulk_load(
        indexed
            .iter()
            .enumerate()
            .filter_map(|(i, x)| {
                x.as_ref()
                    .map(|x| GeomWithData::new(Rectangle::from_corners(x.lo, x.hi), i))
            })
            .collect(),
    );
    let d2 = d * d;
    let mut pairs = Vec::new();
    for (a, xa) in indexed.iter().enumerate() {
        let Some(xa) = xa else { continue };
        let grown = AABB::from_corners(
            [xa.lo[0] - d, xa.lo[1] - d, xa.lo[2] - d],
            [xa.hi[0] + d, xa.hi[1] + d, xa.hi[2] + d],
        );
        let mut candidates: Vec<usize> = boxes
            .locate_in_envelope_intersecting(&grown)
            .map(|g| g.data)
            .filter(|&b| b > a && groups[b] == groups[a])
            .collect();
        candidates.sort_unstable();
        for b in candidates {
            let Some(xb) = &indexed[b] else { continue };
            let Some(best) = closest_pair(&xa.tree, &xb.tree, d2) else {
                continue;
            };
            let (dist2, va, vb) = (best.distance_2, best.a, best.b);
            let (ra, rb) = (ribbons[a], ribbons[b]);
            let (na, nb) = (normal_at(ra, va), normal_at(rb, vb));
            let dot = na.dot(nb);
            pairs.push(NeighbourPair {
                a,
                b,
                agree: dot > 0.0,
                at: (ra.points[va] + rb.points[vb]) * 0.5,
                distance: dist2.sqrt(),
                angle_deg: na.cross(nb).length().atan2(dot).to_degrees(),
            });
        }
    }
    Ok(pairs)
}

/// Which ribbons to flip so that each agrees in polarity with its neighbours.
///
/// `pairs` are neighbour comparisons (from [`compare_neighbours`], or built by hand)
/// between `ribbons` ribbons; `locked[i]` marks a ribbon whose polarity a geologist set
/// (an overturned flag), which is never flipped (missing entries count as unlocked).
/// Pairs naming a ribbon `>= ribbons`, or the same ribbon twice, are ignored; a pair
/// given twice counts twice. Returns the indices of the ribbons to flip, ascending.
///
/// # The rule
/// Each connected group of neighbours (ribbons linked by pairs) is settled on its own.
/// 1. **Consistent groups.** If the polarities can be made to agree on every pair (no
///    loop of neighbours with an odd number of disagreements) there are exactly two
///    ways to do it, flipping complementary sets of ribbons: two polarity classes. The
///    smaller class is flipped — the minority joins the majority — so every pair
///    agrees afterwards. This sees whole chains: of five ribbons in a row whose last two
///    are reversed those two are flipped, although neither disagrees with a majority of
///    its own neighbours (the fourth has one of each, the fifth agrees with the fourth).
///    If both classes have the same size the group is a **tie**
///    and nothing in it is flipped (there is no telling which half is right; the
///    disagreeing pairs stay for the geologist to see). If the smaller class holds a
///    locked ribbon, the group goes to step 2 instead: a flagged ribbon is not
///    outvoted, but neither does it overrule the majority of the group.
/// 2. **Contradictory groups** (a loop with an odd number of disagreements, where no
///    choice makes every pair agree), and groups whose minority is locked: the
///    per-ribbon majority rule. Repeatedly the unlocked ribbon that disagrees with the
///    most neighbours more than it agrees with (the lowest index among equals) is
///    flipped, until every unlocked ribbon agrees with at least half its neighbours (a
///    ribbon with as many agreeing as disagreeing neighbours is a tie and stays). Each
///    flip strictly increases the number of agreeing pairs, so this ends after at most
///    `pairs.len()` flips. A ribbon whose only neighbour is a locked ribbon follows it.
///
/// Outside tied groups, therefore, no unlocked ribbon disagrees with a majority of its
/// neighbours after the flips.
pub fn align_neighbours(pairs: &[NeighbourPair], ribbons: usize, locked: &[bool]) -> Vec<usize> {
    let is_locked = |i: usize| locked.get(i).copied().unwrap_or(false);
    let mut adjacent: Vec<Vec<(usize, bool)>> = vec![Vec::new(); ribbons];
    for p in pairs {
        if p.a < ribbons && p.b < ribbons && p.a != p.b {
            adjacent[p.a].push((p.b, p.agree));
            adjacent[p.b].push((p.a, p.agree));
        }
    }
    let mut flip = vec![false; ribbons];
    // Ribbons whose group goes to step 2.
    let mut by_majority = vec![false; ribbons];

    // 1. Two-colour each connected group: colour[j] = colour[i] where i and j agree,
    // the other colour where they disagree.
    let mut colour: Vec<Option<bool>> = vec![None; ribbons];
    let mut stack = Vec::new();
    for root in 0..ribbons {
        if colour[root].is_some() || adjacent[root].is_empty() {
            continue;
        }
        colour[root] = Some(false);
        stack.push(root);
        let mut members = Vec::new();
        let mut consistent = true;
        while let Some(i) = stack.pop() {
            members.push(i);
            let ci = colour[i].unwrap_or(false);
            for &(j, agree) in &adjacent[i] {
                let want = ci ^ !agree;
                match colour[j] {
                    None => {
                        colour[j] = Some(want);
                        stack.push(j);
                    }
                    Some(cj) => consistent &= cj == want,
                }
            }
        }
        if consistent {
            let (ones, zeros): (Vec<usize>, Vec<usize>) =
                members.iter().partition(|&&i| colour[i] == Some(true));
            let minority = match ones.len().cmp(&zeros.len()) {
                std::cmp::Ordering::Less => ones,
                std::cmp::Ordering::Greater => zeros,
                std::cmp::Ordering::Equal => continue,
            };
            if !minority.iter().any(|&i| is_locked(i)) {
                for i in minority {
                    flip[i] = true;
                }
                continue;
            }
        }
        for i in members {
            by_majority[i] = true;
        }
    }

    // 2. The per-ribbon majority rule, greedily. excess[i] = disagreeing minus agreeing
    // neighbours of i under the current flips (nothing is flipped yet in these groups).
    let mut excess: Vec<i64> = adjacent
        .iter()
        .map(|adj| adj.iter().map(|&(_, a)| if a { -1 } else { 1 }).sum())
        .collect();
    let eligible = |i: usize| by_majority[i] && !is_locked(i);
    // Largest excess first, then the lowest index; stale entries are skipped.
    let mut heap: BinaryHeap<(i64, Reverse<usize>)> = (0..ribbons)
        .filter(|&i| eligible(i) && excess[i] > 0)
        .map(|i| (excess[i], Reverse(i)))
        .collect();
    while let Some((e, Reverse(i))) = heap.pop() {
        if e != excess[i] || e <= 0 {
            continue;
        }
        flip[i] = !flip[i];
        excess[i] = -excess[i];
        for &(j, a) in &adjacent[i] {
            // The pair (i, j) agrees now exactly when it disagreed before.
            excess[j] += if a ^ flip[i] ^ flip[j] { -2 } else { 2 };
            if eligible(j) && excess[j] > 0 {
                heap.push((excess[j], Reverse(j)));
            }
        }
    }
    (0..ribbons).filter(|&i| flip[i]).collect()
}

impl Ribbon {
    /// Reverse the ribbon's polarity: every orientation is reversed
    /// ([`Orientation::reversed`](crate::orient::Orientation::reversed)) and every
    /// triangle's winding with it, so the triangles face the new way-up. The vertices,
    /// down-dip directions and `upward_columns` do not change, and
    /// `folded_triangles` stays the same set (a triangle facing away from the old
    /// way-up faces away from the new one). Flipping twice gives back the ribbon.
    pub fn flip_polarity(&mut self) {
        for o in &mut self.orientations {
            *o = o.reversed();
        }
        for t in &mut self.triangles {
            t.swap(1, 2);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pair(a: usize, b: usize, agree: bool) -> NeighbourPair {
        NeighbourPair {
            a,
            b,
            agree,
            at: DVec3::ZERO,
            distance: 0.0,
            angle_deg: if agree { 0.0 } else { 180.0 },
        }
    }

    /// A chain 0 - 1 - ... - (n-1) whose ribbons have the given polarities.
    fn chain(polarity: &[bool]) -> Vec<NeighbourPair> {
        (1..polarity.len())
            .map(|i| pair(i - 1, i, polarity[i - 1] == polarity[i]))
            .collect()
    }

    /// Does every pair agree after flipping `flips`?
    fn all_agree(pairs: &[NeighbourPair], flips: &[usize]) -> bool {
        pairs
            .iter()
            .all(|p| p.agree ^ flips.contains(&p.a) ^ flips.contains(&p.b))
    }

    #[test]
    fn align_neighbours_chains_flip_the_minority_and_ties_nothing() {
        let cases: [(&[bool], &[usize]); 7] = [
            (&[true, true, false], &[2]),
            (&[true, false, true], &[1]),
            (&[false, true, true, true], &[0]),
            (&[true, true, true, false, false], &[3, 4]),
            (&[true, true, false, false, true, true, true], &[2, 3]),
            (&[true, true, false, false], &[]),
            (&[true, false], &[]),
        ];
        for (polarity, want) in cases {
            let pairs = chain(polarity);
            let got = align_neighbours(&pairs, polarity.len(), &[]);
            assert_eq!(got, want, "chain with polarities {polarity:?}");
            if !want.is_empty() {
                assert!(all_agree(&pairs, &got), "chain {polarity:?} flips {got:?}");
            }
        }
    }

    #[test]
    fn align_neighbours_locked_ribbons_are_never_flipped() {
        // A reversed ribbon at the end of a chain, locked: left alone, and its neighbour
        // has a tie (one agreeing, one disagreeing), so nothing flips.
        let pairs = chain(&[true, true, false]);
        assert_eq!(
            align_neighbours(&pairs, 3, &[false, false, true]),
            Vec::<usize>::new()
        );
        // The minority of a chain holds a locked ribbon: the chain is left as it is.
        let pairs = chain(&[true, true, true, false, false]);
        assert_eq!(
            align_neighbours(&pairs, 5, &[false, false, false, false, true]),
            Vec::<usize>::new()
        );
        // A locked centre of a star, reversed with respect to its three leaves: each
        // leaf's only neighbour disagrees, so the leaves follow the locked centre.
        let pairs = [pair(0, 1, false), pair(0, 2, false), pair(0, 3, false)];
        assert_eq!(align_neighbours(&pairs, 4, &[true]), vec![1, 2, 3]);
        assert_eq!(align_neighbours(&pairs, 4, &[]), vec![0]);
    }

    #[test]
    fn align_neighbours_contradictory_loop_settles_by_majority() {
        // A triangle of ribbons with one disagreeing pair cannot be made to agree
        // everywhere; each ribbon has at most one disagreeing neighbour out of two, a
        // tie, so nothing flips.
        let pairs = [pair(0, 1, true), pair(1, 2, true), pair(0, 2, false)];
        assert_eq!(align_neighbours(&pairs, 3, &[]), Vec::<usize>::new());
        // Ribbon 3 disagrees with all three of a contradictory triangle: flipped.
        let mut more = pairs.to_vec();
        more.extend([pair(0, 3, false), pair(1, 3, false), pair(2, 3, false)]);
        assert_eq!(align_neighbours(&more, 4, &[]), vec![3]);
        // Junk pairs are ignored.
        let junk = [pair(0, 0, false), pair(1, 9, false)];
        assert_eq!(align_neighbours(&junk, 2, &[]), Vec::<usize>::new());
    }

    /// Union-find with parity: `find` gives the root and whether `i` has the opposite
    /// polarity class of its root.
    struct Parity(Vec<(usize, bool)>);
    impl Parity {
        fn find(&self, mut i: usize) -> (usize, bool) {
            let mut odd = false;
            while self.0[i].0 != i {
                odd ^= self.0[i].1;
                i = self.0[i].0;
            }
            (i, odd)
        }
        /// Join i and j as same (`differ` false) or opposite classes; false when that
        /// contradicts what is known.
        fn join(&mut self, i: usize, j: usize, differ: bool) -> bool {
            let ((ri, pi), (rj, pj)) = (self.find(i), self.find(j));
            if ri == rj {
                return (pi ^ pj) == differ;
            }
            self.0[ri.max(rj)] = (ri.min(rj), pi ^ pj ^ differ);
            true
        }
    }

    #[test]
    fn align_neighbours_random_graphs_against_an_oracle() {
        let mut rng = crate::demo::SplitMix64::new(20261215);
        let mut seen = [0usize; 3];
        for case in 0..1000 {
            let n = 2 + (rng.next_u64() % 12) as usize;
            let m = (rng.next_u64() % (2 * n as u64 + 1)) as usize;
            let polarity: Vec<bool> = (0..n).map(|_| rng.uniform() < 0.7).collect();
            let noisy = rng.uniform() < 0.3;
            let pairs: Vec<NeighbourPair> = (0..m)
                .map(|_| {
                    let a = (rng.next_u64() % n as u64) as usize;
                    let b = (rng.next_u64() % n as u64) as usize;
                    let mut agree = polarity[a] == polarity[b];
                    if noisy && rng.uniform() < 0.2 {
                        agree = !agree;
                    }
                    pair(a.min(b), a.max(b), agree)
                })
                .collect();
            let locked: Vec<bool> = (0..n).map(|_| rng.uniform() < 0.15).collect();
            let flips = align_neighbours(&pairs, n, &locked);
            let flipped = |i: usize| flips.contains(&i);
            let ctx = format!("case {case}: pairs {pairs:?}, locked {locked:?}, flips {flips:?}");

            // The oracle's view of the groups.
            let mut uf = Parity((0..n).map(|i| (i, false)).collect());
            let mut contradictory = vec![false; n];
            for p in pairs.iter().filter(|p| p.a != p.b) {
                if !uf.join(p.a, p.b, !p.agree) {
                    contradictory[p.a] = true;
                }
            }
            let root_of: Vec<(usize, bool)> = (0..n).map(|i| uf.find(i)).collect();
            for r in 0..n {
                let members: Vec<usize> = (0..n).filter(|&i| root_of[i].0 == r).collect();
                if members.len() < 2 {
                    continue;
                }
                let bad = members.iter().any(|&i| contradictory[i]);
                let odd: Vec<usize> = members.iter().copied().filter(|&i| root_of[i].1).collect();
                let even: Vec<usize> = members.iter().copied().filter(|&i| !root_of[i].1).collect();
                let minority = if odd.len() < even.len() { &odd } else { &even };
                let tie = odd.len() == even.len();
                let group_flips: Vec<usize> =
                    members.iter().copied().filter(|&i| flipped(i)).collect();
                if !bad && tie {
                    seen[0] += 1;
                    assert!(group_flips.is_empty(), "tied group {members:?}: {ctx}");
                    continue;
                }
                if !bad && !minority.iter().any(|&i| locked[i]) {
                    seen[1] += 1;
                    assert_eq!(&group_flips, minority, "group {members:?}: {ctx}");
                    continue;
                }
                seen[2] += 1;
                for &i in &members {
                    assert!(!(locked[i] && flipped(i)), "locked {i} flipped: {ctx}");
                    if locked[i] {
                        continue;
                    }
                    let (mut agree, mut disagree) = (0, 0);
                    for p in pairs
                        .iter()
                        .filter(|p| p.a != p.b && (p.a == i || p.b == i))
                    {
                        if p.agree ^ flipped(p.a) ^ flipped(p.b) {
                            agree += 1;
                        } else {
                            disagree += 1;
                        }
                    }
                    assert!(
                        disagree <= agree,
                        "ribbon {i} disagrees with {disagree} of {} neighbours: {ctx}",
                        agree + disagree
                    );
                }
            }
            // Ribbons without neighbours are never flipped.
            for &i in &flips {
                assert!(
                    pairs.iter().any(|p| p.a != p.b && (p.a == i || p.b == i)),
                    "lonely ribbon {i} flipped: {ctx}"
                );
            }
        }
        // Each kind of group was met often enough to mean something.
        assert!(
            seen.iter().all(|&k| k > 50),
            "groups seen (tied, consistent, majority): {seen:?}"
        );
    }
}
