% actions.lp -- the action move(obj,loc,orient): effects, inertia, preconditions.
%
% Input : object/1, loc/1, orient/1, is_at/3, ori_is/3, tcell/3, below/3 at time t-1;
%         external step_on(t): step t is within the horizon being solved;
%         external idle_ok: a step may hold no action (anytime search)
% Output: moved(O,t), dest(L,t), rot(R,t): the action move(O,L,R) executed
%         between time t-1 and t, one atom per argument (operator splitting:
%         one action per step, so the three name it exactly);
%         is_at/3, ori_is/3, tcell/3, below/3 at time t; dest_cell/2, the
%         destination's table cell
%
% Splitting grounds objects + locations + orientations choice atoms per step
% instead of their product, and no law below needs all three arguments at once.

#program base.
% Anytime search (seeplan.planning.anytime): a step may hold no action, so a
% horizon holds every plan of that many steps or fewer.
#external idle_ok.

#program step(t).
#external step_on(t).

% Exactly one action per step (no concurrency, no no-op): the horizon is the plan length.
% Steps grounded beyond the horizon being solved are switched off (no action, inertia only).
% With idle_ok, a step may idle instead, and the idle steps come last (one plan, one model).
{ idle(t) } :- step_on(t), idle_ok.
:- idle(t-1), step_on(t), not idle(t).
1 { moved(O,t) : object(O) } 1 :- step_on(t), not idle(t).
1 { dest(L,t) : loc(L) } 1 :- step_on(t), not idle(t).
1 { rot(R,t) : orient(R) } 1 :- step_on(t), not idle(t).
% move(obj,loc,orient) is an action only for loc /= obj
:- moved(O,t), dest(O,t).

% move(obj,loc,orient) causes is_at(obj)=loc
is_at(O,L,t)  :- moved(O,t), dest(L,t).
% move(obj,loc,orient) causes ori_is(obj)=orient
ori_is(O,R,t) :- moved(O,t), rot(R,t).

% inertial is_at, ori_is: fluents keep their values unless caused otherwise
is_at(O,L,t)  :- is_at(O,L,t-1),  not moved(O,t).
ori_is(O,R,t) :- ori_is(O,R,t-1), not moved(O,t).

% nonexecutable move(obj,loc,orient) if is_at(obj')=obj          (something is on obj)
:- moved(O,t), is_at(_,O,t-1).
% nonexecutable move(obj,loc,orient) if is_at(obj')=loc          (loc is taken)
:- dest(L,t), is_at(_,L,t-1).
% The two other preconditions need no rule of their own: they follow from
% these two.  nonexecutable move(obj,loc,orient) if is_at(obj)=loc: then loc
% is taken, by obj.  nonexecutable move(obj,loc,orient) if is_below(obj,loc):
% then something is on obj.  (Each is an objects x locations rule per step.)

% The static laws of is_below (base.lp) at time t.  Only the moved object's
% support changes, and nothing stands on it (the preconditions above), so
% is_below(L,O) is the law's closure over the destination for the moved
% object, and its value at t-1 for every other: the same fluent, grounded in
% objects x locations per step instead of objects^2 x locations.
% caused is_below(L,obj) if is_at(obj)=L          (L is the destination)
% caused is_below(L,obj) if is_at(obj)=P & is_below(L,P)
% For a cell L: tcell(O,L,t); the destination's table cell is dest_cell/2.
dest_cell(C,t) :- dest(C,t), cell(C).
dest_cell(C,t) :- dest(P,t), object(P), tcell(P,C,t-1).
tcell(O,C,t) :- moved(O,t), dest_cell(C,t).
tcell(O,C,t) :- tcell(O,C,t-1), not moved(O,t).
% For an object L: below(L,O,t).
dest_below(P,t) :- dest(P,t), object(P).
dest_below(Q,t) :- dest(P,t), object(P), below(Q,P,t-1).
below(P,O,t) :- moved(O,t), dest_below(P,t).
below(P,O,t) :- below(P,O,t-1), not moved(O,t).
