# Filled in by the transport work; see the issues.
