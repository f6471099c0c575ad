% levers.lp -- search control for the shortest horizon: a redundant constraint
% and a symmetry breaking, each under an external switch.  Loaded with
% Planner(levers=True); seeplan.planning.levers says when each is on.
%
% Input : move/4, moved/2, is_at/3 (actions.lp, base.lp)
% Output: none (integrity constraints only)
%         externals prune (lever 1), prune_orient (lever 2), prune_cells (lever 3),
%         false by default

#program base.
#external prune.
#external prune_orient.
#external prune_cells.

% Lever 3's cells: empty at the start and named by no goal.
goal_cell(C) :- goal_below(C,_), cell(C).
goal_cell(C) :- goal_at(_,C), cell(C).
spare(C) :- cell(C), not init_at(_,C), not goal_cell(C).

#program step(t).

% Lever 1 (redundant): two moves of one object in a row that do not bring it
% back where it stood are never part of a shortest plan -- the one move from
% the start to the second destination passes the same preconditions and the
% same checks, and reaches the same state one step earlier.  (Moving back to
% the start re-orients in place and cannot be shortened.)
% C+ : nonexecutable move(obj,loc,orient) if moved(obj) at t-1 & loc /= is_at(obj) at t-2
:- prune, move(O,L,_,t), moved(O,t-1), is_at(O,L0,t-2), L != L0.

% Lever 2 (symmetry): with no check decided to fail and no orientation goal,
% the orientation of a move changes nothing that matters; trying vert only
% decides whether a horizon has a plan.  Switched off before the plans of
% the shortest horizon are enumerated, so no plan is lost.
:- prune_orient, move(_,_,R,t), R != vert.

% Lever 3 (symmetry): with no check decided to fail, spare cells (empty at the
% start, in no goal) are interchangeable; a horizon is refuted using them in
% order -- a move to a spare cell needs every smaller spare cell used before.
% Switched off with lever 2, before the shortest horizon is enumerated.
used(C,t) :- move(_,C,_,t), spare(C).
used(C,t) :- used(C,t-1), spare(C).
:- prune_cells, move(_,C,_,t), spare(C), spare(C2), C2 < C, not used(C2,t-1).
