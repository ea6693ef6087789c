name: bad_plugin_path
plugin_path: [no_such_plugins]
nodes:
  gen: {kind: basic.signal}
