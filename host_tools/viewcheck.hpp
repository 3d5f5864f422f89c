// Geometry checks of one detected view (docs/DESIGN.md section 5.6): merged
// corners and a grid that is not consistently ordered. Standard library only
// (no OpenCV, no zcal), so that it is unit-tested on its own.
//
// The board points of a view must lie on a lattice: X = X0 + i*sx, Y = Y0 + j*sy
// with integers i, j (a chessboard or ChArUco view, whole or cut by the frame).
// Two corners are grid neighbours when their (i, j) differ by one in one index.
//
//   merged:  a neighbour pair closer in the image than kMergeFraction of the local
//            spacing: the median image length of the parallel neighbour edges
//            next to it (the same edge one row or column over, and the edges that
//            continue it). Sub-pixel refinement with a window wider than the
//            squares pulls two corners onto one saddle; this catches it.
//   order:   a grid cell (four neighbours around a square) that is not a convex
//            quadrilateral turning the same way as most cells: corners swapped,
//            a row reversed, or a corner on the wrong saddle. Cells with a merged
//            edge are left out of it (degenerate, not misordered), and a grid
//            order fault is reported before merged pairs (a misordered corner
//            also makes its neighbours' edges look short against long diagonals).
#ifndef ZCAL_HOST_VIEWCHECK_HPP
#define ZCAL_HOST_VIEWCHECK_HPP

#include <string>

#include "corners.hpp"

namespace zc {

// A pair closer than this fraction of its local spacing is "merged".
constexpr double kMergeFraction = 0.5;

struct ViewCheck {
    enum class Kind { Ok, NotLattice, Merged, Order };
    Kind kind = Kind::Ok;
    std::string cause;      // "" for Ok; "merged corners", "grid order" or "not a lattice"
    std::string detail;     // names the corners: "(2,0)-(3,0) 0.001 px apart, spacing 14.2 px"
    double min_ratio = 0;   // smallest neighbour distance / its local spacing (0 when no pair was measured)
    std::size_t pairs = 0;  // neighbour pairs checked
    std::size_t cells = 0;  // cells checked
};

// Checks view v. NotLattice when its board points are not on a lattice (too
// few points, or coordinates that are not integer steps): nothing checked.
ViewCheck check_view(const CornerView &v);

// True when the check found a fault (Merged or Order).
inline bool view_faulty(const ViewCheck &c) {
    return c.kind == ViewCheck::Kind::Merged || c.kind == ViewCheck::Kind::Order;
}

}  // namespace zc

#endif
