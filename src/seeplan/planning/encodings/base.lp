% base.lp -- sorts and the initial state.
%
% Input  (facts from seeplan.planning.facts, program base):
%   object/1, cell/1, orient/1, in_front/2  (in_front(C1,C2): C1 is in front of C2)
%   init_at/2, init_ori/2                   (the initial state)
% Output: loc/1; is_at/3, ori_is/3, tcell/3 and below/3 at time 0.
%
% Fluents of the C+ description are functional: is_at(obj)=loc is the atom
% is_at(Obj,Loc,T) and ori_is(obj)=orient the atom ori_is(Obj,Orient,T).
% The action move(obj,loc,orient) is split into its three arguments
% (actions.lp): shown are moved/2, dest/2 and rot/2, one of each per step.

#program base.

% Locations are grid cells or other objects.
loc(L) :- cell(L).
loc(O) :- object(O).

% 0: is_at(obj)=loc, ori_is(obj)=orient  -- the initial state of the query.
is_at(O,L,0)  :- init_at(O,L).
ori_is(O,R,0) :- init_ori(O,R).

% caused is_below(L,O) if is_at(O)=L
% caused is_below(L,O) if is_at(O)=P & is_below(L,P)
% is_below(L,O) with L a cell is tcell(O,L): the cell under O's stack (one
% per object); with L an object, below(L,O).
tcell(O,C,0) :- is_at(O,C,0), cell(C).
tcell(O,C,0) :- is_at(O,P,0), object(P), tcell(P,C,0).
below(P,O,0) :- is_at(O,P,0), object(P).
below(Q,O,0) :- is_at(O,P,0), object(P), below(Q,P,0).
% (at later times actions.lp derives is_below from the move: the same laws,
% restricted to the one object whose support changes.)

#show moved/2.
#show dest/2.
#show rot/2.
