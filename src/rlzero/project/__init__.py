"""The *project* step: ground any video in the agent's own observations by frame-stack retrieval."""

from ..lazy import lazy_attributes

_WHERE = {
    **dict.fromkeys(("EmbeddingError", "FrameEmbeddings", "build_embeddings", "open_embeddings"), "embeddings"),
    **dict.fromkeys(("INDEX_KINDS", "IndexMismatchError", "ProjectionIndex", "build_index", "chunked_search"), "index"),
    **dict.fromkeys(("Projection", "project_video", "retrieved_frames", "side_by_side"), "projection"),
    **dict.fromkeys(("STACK_MODES", "stack_embeddings"), "stacks"),
    **dict.fromkeys(("VideoError", "load_video", "resize_frames", "to_rgb_frames"), "video"),
}
__all__ = sorted(_WHERE)
# Importing ``rlzero.project.cli`` (every ``rlzero`` command) must not pull zarr, FAISS and torch.
__getattr__ = lazy_attributes(__name__, _WHERE)
