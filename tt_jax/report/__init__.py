"""A run's report: one self-contained HTML file (`tt-jax report`). `data` collects the numbers from the run
folder (history, analysis JSON, the best pairs' replayed games; a perceptual crossing run's trials on the ring
from `ring`), `page` packs them and the page's own script into the file. Nothing in the page is fetched: it works
from the file system, offline."""
