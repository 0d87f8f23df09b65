//! The Gauss-Seidel evaluation order, from the direct feedthrough that FMUs declare.
//!
//! Variable graph: an edge from each connected output to the input it feeds, and from each input
//! to every output of the same component that depends on it (ModelStructure `<Outputs>`
//! dependencies; a missing `dependencies` attribute means "depends on all inputs"). A cycle in
//! this graph is an algebraic loop: no evaluation order gives consistent values at a
//! communication point, and it is reported with its variables.
//!
//! Component order: component A must be evaluated before component B when an output of A feeds an
//! input of B that has direct feedthrough (to any output of B). Inputs without feedthrough put no
//! constraint on the order: they are only needed when B steps, after every component has been
//! evaluated. So a component without feedthrough breaks every loop it is part of: its outputs at
//! t_k are known before anyone's inputs are set. Ties are broken by document order.

use super::resolved::{ResolvedComponent, ResolvedConnection, Source};

/// Why no order exists.
#[derive(Debug, PartialEq, Eq)]
pub(crate) enum OrderError {
    /// Variable names `component.variable` around the loop, first repeated at the end; and the
    /// index of a connection on the loop (for the error's location).
    AlgebraicLoop {
        path: Vec<String>,
        connection: usize,
    },
    /// Components left unordered although no variable-level loop exists.
    ComponentCycle { components: Vec<usize> },
}

/// The order in which Gauss-Seidel evaluates the components at a communication point.
pub(crate) fn gauss_seidel_order(
    components: &[ResolvedComponent],
    connections: &[ResolvedConnection],
) -> Result<Vec<usize>, OrderError> {
    find_algebraic_loop(components, connections)?;
    topological_order(components, connections)
}

/// Node numbering of the variable graph: per component, its inputs, then its outputs.
struct Nodes {
    offsets: Vec<usize>,
    count: usize,
}

impl Nodes {
    fn new(components: &[ResolvedComponent]) -> Self {
        let mut offsets = Vec::with_capacity(components.len());
        let mut count = 0;
        for component in components {
            offsets.push(count);
            count += component.inputs.len() + component.outputs.len();
        }
        Self { offsets, count }
    }

    fn input(&self, component: usize, port: usize) -> usize {
        self.offsets[component] + port
    }

    fn output(&self, components: &[ResolvedComponent], component: usize, port: usize) -> usize {
        self.offsets[component] + components[component].inputs.len() + port
    }

    /// `(component, Some(input) | None, output)` of a node, and whether it is an output.
    fn name(&self, components: &[ResolvedComponent], node: usize) -> (String, bool) {
        let component = self.offsets.partition_point(|&o| o <= node) - 1;
        let local = node - self.offsets[component];
        let owner = &components[component];
        if local < owner.inputs.len() {
            (
                format!("{}.{}", owner.name, owner.inputs[local].name),
                false,
            )
        } else {
            let port = local - owner.inputs.len();
            (format!("{}.{}", owner.name, owner.outputs[port].name), true)
        }
    }
}

fn find_algebraic_loop(
    components: &[ResolvedComponent],
    connections: &[ResolvedConnection],
) -> Result<(), OrderError> {
    let nodes = Nodes::new(components);
    // Edges with the connection they come from (None for feedthrough inside a component).
    let mut edges: Vec<Vec<(usize, Option<usize>)>> = vec![Vec::new(); nodes.count];
    for (c, component) in components.iter().enumerate() {
        for (q, output) in component.outputs.iter().enumerate() {
            for &p in &output.depends_on {
                edges[nodes.input(c, p)].push((nodes.output(components, c, q), None));
            }
        }
    }
    for (index, connection) in connections.iter().enumerate() {
        if let Source::Output { component, port } = connection.source {
            edges[nodes.output(components, component, port)].push((
                nodes.input(connection.component, connection.input),
                Some(index),
            ));
        }
    }

    // Iterative depth-first search; a back edge to a node on the stack closes a cycle.
    const WHITE: u8 = 0;
    const GREY: u8 = 1;
    const BLACK: u8 = 2;
    let mut colour = vec![WHITE; nodes.count];
    // (node, next edge to explore, connection of the edge that led here)
    let mut stack: Vec<(usize, usize, Option<usize>)> = Vec::new();
    for root in 0..nodes.count {
        if colour[root] != WHITE {
            continue;
        }
        colour[root] = GREY;
        stack.push((root, 0, None));
        while let Some(&mut (node, ref mut next, _)) = stack.last_mut() {
            if let Some(&(target, via)) = edges[node].get(*next) {
                *next += 1;
                match colour[target] {
                    WHITE => {
                        colour[target] = GREY;
                        stack.push((target, 0, via));
                    }
                    GREY => {
                        let start = stack.iter().position(|&(n, _, _)| n == target).unwrap_or(0);
                        // The cycle's nodes, and for each the connection of the edge leaving it.
                        let mut cycle: Vec<(usize, Option<usize>)> = Vec::new();
                        for i in start..stack.len() {
                            let leaving = stack.get(i + 1).map_or(via, |&(_, _, v)| v);
                            cycle.push((stack[i].0, leaving));
                        }
                        return Err(loop_error(components, &nodes, cycle));
                    }
                    _ => {}
                }
            } else {
                colour[node] = BLACK;
                stack.pop();
            }
        }
    }
    Ok(())
}

fn loop_error(
    components: &[ResolvedComponent],
    nodes: &Nodes,
    mut cycle: Vec<(usize, Option<usize>)>,
) -> OrderError {
    // Start at the output with the smallest node number: a stable, readable rotation.
    let first_output = cycle
        .iter()
        .enumerate()
        .filter(|(_, (node, _))| nodes.name(components, *node).1)
        .min_by_key(|(_, (node, _))| *node)
        .map_or(0, |(i, _)| i);
    cycle.rotate_left(first_output);
    let mut path: Vec<String> = cycle
        .iter()
        .map(|&(node, _)| nodes.name(components, node).0)
        .collect();
    if let Some(first) = path.first().cloned() {
        path.push(first);
    }
    let connection = cycle.iter().find_map(|&(_, via)| via).unwrap_or(0);
    OrderError::AlgebraicLoop { path, connection }
}

fn topological_order(
    components: &[ResolvedComponent],
    connections: &[ResolvedConnection],
) -> Result<Vec<usize>, OrderError> {
    let n = components.len();
    let mut successors: Vec<Vec<usize>> = vec![Vec::new(); n];
    let mut in_degree = vec![0usize; n];
    let mut self_dependent = vec![false; n];
    for connection in connections {
        let Source::Output {
            component: from, ..
        } = connection.source
        else {
            continue;
        };
        let to = connection.component;
        if !components[to].inputs[connection.input].feedthrough {
            continue;
        }
        if from == to {
            self_dependent[to] = true;
        } else if !successors[from].contains(&to) {
            successors[from].push(to);
            in_degree[to] += 1;
        }
    }
    if let Some(component) = self_dependent.iter().position(|&s| s) {
        return Err(OrderError::ComponentCycle {
            components: vec![component],
        });
    }
    let mut order = Vec::with_capacity(n);
    let mut placed = vec![false; n];
    while order.len() < n {
        // The first component (document order) whose predecessors are all placed.
        let Some(next) = (0..n).find(|&c| !placed[c] && in_degree[c] == 0) else {
            return Err(OrderError::ComponentCycle {
                components: (0..n).filter(|&c| !placed[c]).collect(),
            });
        };
        placed[next] = true;
        order.push(next);
        for &successor in &successors[next] {
            in_degree[successor] -= 1;
        }
    }
    Ok(order)
}
