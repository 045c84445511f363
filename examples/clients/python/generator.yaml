# openapi-python-client configuration for the generated client of docs/clients.md and CI.
# No post-generation hooks: the generated code is used as it is, not committed or formatted.
post_hooks: []
