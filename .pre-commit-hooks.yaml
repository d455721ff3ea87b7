# animsdl as a pre-commit hook: https://pre-commit.com
#   repos:
#     - repo: <this repository's URL>
#       rev: <a tag or commit>
#       hooks:
#         - id: animsdl
- id: animsdl
  name: animsdl validate
  description: Check Alias Animation SDL files and report every problem with its position.
  entry: animsdl validate --fail-on error
  language: python
  files: '(?i)\.sdl$'
  require_serial: true
