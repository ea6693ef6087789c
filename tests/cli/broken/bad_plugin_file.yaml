name: bad_plugin_file
# A pipeline file is not a plugin library.
plugin_path:
  - bad_plugin_file.yaml
nodes:
  gen: {kind: basic.signal}
