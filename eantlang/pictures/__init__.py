"""The pictures: :mod:`.graph` (a genome as a networkx graph and back), :mod:`.draw`
(graphviz drawings of the paper's figures), :mod:`.plotting` (the figures of matplotlib,
written atomically) and :mod:`.frames` (the numpy rasteriser of the environments' frames).
"""
