name: missing_nodes
duration: 1
