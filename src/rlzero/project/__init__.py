"""The *project* step: ground any video in the agent's own observations by frame-stack retrieval."""

from .embeddings import EmbeddingError, FrameEmbeddings, build_embeddings, open_embeddings
from .index import INDEX_KINDS, IndexMismatchError, ProjectionIndex, build_index, chunked_search
from .projection import Projection, project_video, retrieved_frames, side_by_side
from .stacks import STACK_MODES, stack_embeddings
from .video import VideoError, load_video, resize_frames, to_rgb_frames

__all__ = [
    "INDEX_KINDS", "STACK_MODES", "EmbeddingError", "FrameEmbeddings", "IndexMismatchError", "Projection",
    "ProjectionIndex", "VideoError", "build_embeddings", "build_index", "chunked_search", "load_video",
    "open_embeddings", "project_video", "resize_frames", "retrieved_frames", "side_by_side", "stack_embeddings",
    "to_rgb_frames",
]
