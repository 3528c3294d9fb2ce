//! The paper spec is the scenario of SCENARIO.md: its graphs, its leader, its observers.

use crate::util;

use cohort::prelude::*;

fn network() -> Model {
    Model::assemble(&util::parse(&util::paper_text())).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn the_four_graphs_are_the_scenarios() {
    // SCENARIO.md, "Topologies": the sender of uav2, uav3, uav4, auv5 in G1..G4
    let table = [
        ("G1", ["uav1", "uav2", "uav3", "uav4"]),
        ("G2", ["uav3", "uav1", "uav1", "uav2"]),
        ("G3", ["uav1", "uav4", "uav2", "uav3"]),
        ("G4", ["uav4", "uav1", "uav1", "uav1"]),
    ];
    let net = network();
    let names = net.agent_names().to_vec();
    assert_eq!(names, ["uav1", "uav2", "uav3", "uav4", "auv5"]);
    let graphs = net.schedule().graphs();
    assert_eq!(graphs.len(), 4);
    for (g, (name, senders)) in graphs.iter().zip(table) {
        assert_eq!(g.name(), name);
        assert!(g.in_neighbors(0).is_empty(), "the leader receives from no agent");
        for (k, sender) in senders.iter().enumerate() {
            let got: Vec<(String, f64)> = g.in_neighbors(k + 1).iter().map(|&(j, w)| (names[j].clone(), w)).collect();
            assert_eq!(got, vec![(sender.to_string(), 1.0)], "{name}: {}", names[k + 1]);
        }
    }
    assert_eq!(net.schedule().switches_until(20.0), vec![5.0, 10.0, 15.0, 20.0]);
}

#[test]
fn every_graph_has_a_directed_spanning_tree_rooted_at_the_leader() {
    let net = network();
    for g in net.schedule().graphs() {
        assert!(g.unreachable_from(&[0]).is_empty(), "{}", g.name());
    }
    for topo in net.topologies() {
        assert!(topo.unreachable().is_empty());
        assert!(!topo.has_cycle());
        assert_eq!(topo.order()[0], 0, "the leader is evaluated first");
    }
}

#[test]
fn thirteen_directed_pairs_carry_range_observers_and_the_leader_follows_the_reference() {
    let net = network();
    let edges = net.edges();
    assert_eq!(edges.iter().filter(|e| e.has_observer && !e.from_reference).count(), 13);
    let reference: Vec<_> = edges.iter().filter(|e| e.from_reference).collect();
    assert_eq!(reference.len(), 1);
    assert_eq!((reference[0].receiver, net.node_name(reference[0].sender)), (0, "circle"));
    assert!(!reference[0].has_observer, "the leader knows its relative position exactly");
}
