# Render tests (label `render`): filled in by the rendering work.
