# yamllint config for deploy/ (used by scripts/check_deploy.py)
extends: default
rules:
  line-length:
    max: 110
  document-start: disable
  truthy:
    check-keys: false
