//! Placeholder: the restricted pickle reader / writer of networkx graphs (`graph.pkl`).
