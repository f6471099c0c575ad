% levers.lp -- search control for the shortest horizon: a redundant constraint
% and a symmetry breaking, each under an external switch.  Loaded with
% Planner(levers=True); seeplan.planning.levers says when each is on.
%
% Input : moved/2, dest/2, rot/2, is_at/3, tcell/3, below/3 (actions.lp, base.lp);
%         spare_first/1, spare_after/2 (facts of seeplan.planning.levers);
%         least_moves(O,K): every plan moves O at least K times, and
%         lower_bound(B): their sum (facts from seeplan.world.lower_bound)
% Output: moved_by/2 (O has moved by time t); integrity constraints only
%         externals prune (lever 1), prune_orient (lever 2), prune_cells (lever 3),
%         false by default; lever 4 is always on (it holds for every plan)

#program base.
#external prune.
#external prune_orient.
#external prune_cells.

% Lever 3's cells: empty at the start and named by no goal, in order;
% spare_after(C0,C): C is the next spare cell after C0 (facts of
% seeplan.planning.levers.spare_facts, so the order costs no quadratic join).
spare(C) :- spare_after(_,C).
spare(C) :- spare_first(C).

#program step(t).

% Lever 1 (redundant): two moves of one object in a row that do not bring it
% back where it stood are never part of a shortest plan -- the one move from
% the start to the second destination passes the same preconditions and the
% same checks, and reaches the same state one step earlier.  (Moving back to
% the start re-orients in place and cannot be shortened.)
% C+ : nonexecutable move(obj,loc,orient) if moved(obj) at t-1 & loc /= is_at(obj) at t-2
back(O,t) :- moved(O,t), dest(L,t), is_at(O,L,t-2).
:- prune, moved(O,t), moved(O,t-1), not back(O,t).

% Lever 2 (symmetry): with no check decided to fail and no orientation goal,
% the orientation of a move changes nothing that matters; trying vert only
% decides whether a horizon has a plan.  Switched off before the plans of
% the shortest horizon are enumerated, so no plan is lost.
:- prune_orient, rot(R,t), R != vert.

% Lever 3 (symmetry): with no check decided to fail, spare cells (empty at the
% start, in no goal) are interchangeable; a horizon is refuted using them in
% order -- a move to a spare cell needs every smaller spare cell used before.
% Switched off with lever 2, before the shortest horizon is enumerated.
used(C,t) :- dest(C,t), spare(C).
used(C,t) :- used(C,t-1), spare(C).
% (used/2 only grows, so requiring the previous spare cell requires them all.)
:- prune_cells, dest(C,t), spare_after(C0,C), not used(C0,t-1).

% Lever 4 (redundant, every horizon): the moves every plan makes
% (seeplan.world.lower_bound).  The search starts at horizon lower_bound(B);
% within a horizon, each such object moves, and at most t-B steps go to
% anything else.
% C+ : a consequence of the laws above (no new law): a plan that leaves a
%      least_moves object unmoved does not reach the goal.
moved_by(O,t) :- moved(O,t).
moved_by(O,t) :- moved_by(O,t-1).
first_move(t) :- moved(O,t), least_moves(O,_), not moved_by(O,t-1).
second_move(t) :- moved(O,t), least_moves(O,2), moved_by(O,t-1), #count{ T : moved(O,T), T < t } = 1.

#program check(t).
:- query(t), least_moves(O,_), not moved_by(O,t).
:- query(t), least_moves(O,2), #count{ T : moved(O,T), T = 1..t } < 2.
:- query(t), lower_bound(B), #count{ T : first_move(T), T = 1..t; T : second_move(T), T = 1..t } < B.
% The same law counted from the other side: the moves of objects no plan
% needs to move, and the repeats of objects it needs to move once, share the
% t-B spare steps.  Redundant with the count above, but it propagates at once
% (at t = B it forbids each such move outright), where the count above acts
% only through first_move/1's support: one unsatisfiable horizon of a
% 12-object bound took 450,000 conflicts without it, 2 with it.
:- query(t), lower_bound(B), #count{ O,T : moved(O,T), T = 1..t, not least_moves(O,_);
                                     O,T : moved(O,T), T = 2..t, least_moves(O,1), moved_by(O,T-1) } > t-B.

#program step(t).
% Lever 5 (domain heuristics, clingo --heuristic=Domain): decide first, and
% true, that a goal object moves; moved, that it goes where its goal wants it
% -- onto its goal location, or onto the top of the stack standing there; and,
% onto an object, a lying orientation first (a lower, steadier stack).
% Heuristics order the search only; they change no answer set.
#heuristic moved(O,t) : goal_below(_,O). [2, true]
#heuristic moved(O,t) : goal_at(O,_). [2, true]
#heuristic dest(L,t) : goal_below(L,O), moved(O,t). [2, true]
#heuristic dest(P,t) : goal_below(L,O), moved(O,t), cell(L), tcell(P,L,t-1), not is_at(_,P,t-1). [2, true]
#heuristic dest(P,t) : goal_below(L,O), moved(O,t), object(L), below(L,P,t-1), not is_at(_,P,t-1). [2, true]
#heuristic dest(L,t) : goal_at(O,L), moved(O,t). [2, true]
#heuristic rot(R,t) : dest(P,t), object(P), orient(R), R != vert. [1, true]
