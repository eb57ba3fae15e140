//! The navigation grid graph: nodes on walkable floor, geodesic distances, oracle actions.
